// The MCAP container, version 0 (https://mcap.dev/spec), as this library writes and reads it:
// the opcodes, the magic, and the records a reader hands back (schemas, channels, statistics,
// chunk indexes, metadata). The byte layout of each record lives in src/records.cpp only.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::record {

// 0x89 "MCAP" '0' "\r\n": begins and ends every file. The '0' is the major version.
inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

// "schema", "chunk", ... for messages; "opcode 0x42" for one this version does not know.
std::string opcode_name(std::uint8_t opcode);

// How the records inside a chunk are compressed. lz4 is the LZ4 frame format.
enum class Compression { none, zstd, lz4 };

// The spec's names: "", "zstd", "lz4".
std::string_view compression_name(Compression compression);

using Metadata = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;  // never 0 (0 means "no schema" in a channel)
  std::string name;      // "sensor_msgs/msg/Image"
  std::string encoding;  // "ros2msg"
  std::vector<std::uint8_t> data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // "cdr"
  Metadata metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;  // 0 when there are no messages
  std::uint64_t message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

// Where a chunk is and what it holds (MCAP Chunk Index).
struct ChunkIndex {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  // the whole record, opcode and length included
  // Channel id → file offset of that channel's Message Index record after the chunk. Empty: no
  // index, the chunk is read record by record.
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

// A Metadata record: a named map of strings (a run's description, say).
struct MetadataRecord {
  std::string name;
  Metadata metadata;
};

}  // namespace vergence::record
