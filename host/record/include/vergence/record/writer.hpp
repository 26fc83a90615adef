// Writing an MCAP file (docs/recording.md, "The file"): magic and Header, then the data
// section — Schema, Channel and Metadata records as they are added, messages in Chunks
// (compressed with zstd, lz4 or not at all), each chunk followed by one Message Index per
// channel in it, and Data End with the data section's CRC — then the summary (Schemas,
// Channels, Statistics, Chunk Indexes, Metadata Indexes), the Summary Offsets, the Footer with
// the summary's CRC, and the magic again.
//
// A chunk is written out as soon as it reaches WriterOptions::chunk_size (and, by default,
// fdatasync'ed), so a robot that loses power loses at most the chunk it was filling; the
// Reader recovers everything before it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "vergence/record/format.hpp"

namespace vergence::record {

struct WriterOptions {
  Compression compression = Compression::zstd;
  // zstd's level. 1 keeps up with two 640×480 rgb8 cameras on one core with room to spare
  // (tests/bench/bench_record: docs/recording.md has the numbers); higher levels buy a few
  // percent of size for a large share of a core.
  int zstd_level = 1;
  // A chunk is closed when its uncompressed records reach this many bytes. Larger chunks
  // compress a little better; smaller ones lose less on a power cut.
  std::size_t chunk_size = std::size_t{1} << 20;
  // fdatasync after every chunk: the chunk is on the disk, not only in the page cache, before
  // the next one is started. Off only where the disk's durability does not matter (benchmarks).
  bool sync_every_chunk = true;
  std::string profile = "ros2";
  std::string library;  // empty: "vergence <version>"
};

class Writer {
 public:
  // Creates (or truncates) the file and writes the magic and the Header. RecordError naming
  // the file if it cannot.
  explicit Writer(const std::filesystem::path& path, WriterOptions options = {});
  // Closes the file if close() was not called; an error then is lost, so call close().
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // A schema (ids from 1). Written to the data section at once and again in the summary.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::uint8_t> data);
  // A channel on a schema added before (or 0: no schema). Ids from 0.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const Metadata& metadata = {});
  // One message into the open chunk; the chunk is written out when it is full.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);
  // A Metadata record (indexed in the summary). Written between chunks: the open chunk first.
  void add_metadata(std::string_view name, const Metadata& metadata);

  // Writes the open chunk out now (and syncs it, if the options say so).
  void flush();
  // The open chunk, Data End, the summary, the Footer and the magic; then the file is closed.
  // Calling it again does nothing. RecordError naming the file on any failure (a full disk).
  void close();

  const Statistics& statistics() const;
  const std::filesystem::path& path() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::record
