// The byte layout of each MCAP record (spec, "Records"), in one place for the writer and the
// reader. put_* append a whole record (opcode, length, content) to a buffer; parse_* read a
// record's content and refuse a short or malformed one with a RecordError naming the offset.
// Fields after the ones this version knows are ignored, as the spec asks.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bytes.hpp"
#include "vergence/record/format.hpp"

namespace vergence::record::detail {

// Opcode and uint64 content length.
inline constexpr std::size_t kRecordPrefixBytes = 9;
// The Footer: prefix and three fields (summary_start, summary_offset_start, summary_crc).
inline constexpr std::size_t kFooterRecordBytes = kRecordPrefixBytes + 8 + 8 + 4;
// The Data End record: prefix and data_section_crc.
inline constexpr std::size_t kDataEndRecordBytes = kRecordPrefixBytes + 4;

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

// A Message record's fields; data points into the buffer it was parsed from.
struct MessageFields {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::uint8_t> data;
};

// A Chunk's header fields; records points into the buffer it was parsed from.
struct ChunkFields {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const std::uint8_t> records;
};

struct MessageIndexEntry {
  std::uint64_t log_time_ns = 0;
  std::uint64_t offset = 0;  // in the chunk's uncompressed records
};

struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

// --- writing -----------------------------------------------------------------------------

// Opens a record: the opcode and a length to be patched by end_record.
std::size_t begin_record(ByteWriter& w, Opcode opcode);
void end_record(std::vector<std::uint8_t>& out, std::size_t at);

void put_header(std::vector<std::uint8_t>& out, const Header& h);
void put_footer(std::vector<std::uint8_t>& out, const Footer& f);
void put_schema(std::vector<std::uint8_t>& out, const Schema& s);
void put_channel(std::vector<std::uint8_t>& out, const Channel& c);
void put_message(std::vector<std::uint8_t>& out, const MessageFields& m);
// The chunk's record up to its compressed bytes (which follow, `compressed_size` of them).
void put_chunk_prefix(std::vector<std::uint8_t>& out, const ChunkFields& c,
                      std::uint64_t compressed_size);
void put_message_index(std::vector<std::uint8_t>& out, std::uint16_t channel_id,
                       std::span<const MessageIndexEntry> entries);
void put_chunk_index(std::vector<std::uint8_t>& out, const ChunkIndex& c);
void put_statistics(std::vector<std::uint8_t>& out, const Statistics& s);
void put_metadata(std::vector<std::uint8_t>& out, const MetadataRecord& m);
void put_metadata_index(std::vector<std::uint8_t>& out, const MetadataIndex& m);
void put_summary_offset(std::vector<std::uint8_t>& out, const SummaryOffset& s);
void put_data_end(std::vector<std::uint8_t>& out, std::uint32_t data_section_crc);

// --- reading: each takes the record's content ---------------------------------------------

Header parse_header(ByteReader r);
Footer parse_footer(ByteReader r);
Schema parse_schema(ByteReader r);
Channel parse_channel(ByteReader r);
MessageFields parse_message(ByteReader r);
ChunkFields parse_chunk(ByteReader r);
std::uint16_t parse_message_index(ByteReader r, std::vector<MessageIndexEntry>& entries);
ChunkIndex parse_chunk_index(ByteReader r);
Statistics parse_statistics(ByteReader r);
MetadataRecord parse_metadata(ByteReader r);
MetadataIndex parse_metadata_index(ByteReader r);
std::uint32_t parse_data_end(ByteReader r);

}  // namespace vergence::record::detail
