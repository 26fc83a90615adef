// Reading an MCAP file, the complete way or the way of a robot that lost power.
//
// A file with its Footer and summary is read through them: the chunk indexes say which chunks
// hold the wanted time range, the message indexes where the wanted channels' messages are in
// each, and the CRCs (summary, data section, every chunk read) are checked — a mismatch is a
// RecordError naming the file, the offset and what disagreed.
//
// A file without a valid Footer (truncated: the writer never closed it) is read from the start,
// record by record; every complete record and every complete chunk is kept, and recovery()
// says where the reading stopped, why, and how many bytes after that are lost ("run.mcap:
// truncated at offset 123456 in a chunk; recovered 41 chunks, 10234 messages; 812 KiB lost").
// A file with nothing to recover (no magic, no complete Header) is refused.
//
// Every length in the file is checked against what is left of it before anything is allocated;
// unknown opcodes are skipped, as the spec asks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "vergence/record/format.hpp"

namespace vergence::record {

struct ReaderOptions {
  // Check the data section's CRC when the file is opened (one pass over the whole file).
  bool verify_data_crc = true;
  // A chunk that says it is larger than this uncompressed is refused.
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 32;
};

// Which messages to read: log times in [start_ns, end_ns), on the named topics (all if empty).
struct ReadFilter {
  std::uint64_t start_ns = 0;
  std::uint64_t end_ns = std::numeric_limits<std::uint64_t>::max();
  std::set<std::string> topics;
};

struct MessageView {
  const Channel& channel;
  std::uint32_t sequence;
  std::uint64_t log_time_ns;
  std::uint64_t publish_time_ns;
  std::span<const std::uint8_t> data;  // valid during the callback only
};

// A message with its bytes, for callers that keep them.
struct RecordedMessage {
  std::uint16_t channel_id = 0;
  std::string topic;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::vector<std::uint8_t> data;
};

// How a file was read.
struct Recovery {
  bool indexed = false;    // through the Footer and the summary
  bool truncated = false;  // read linearly, and the data section did not end properly
  std::uint64_t stopped_at =
      0;                   // the offset where linear reading stopped (file size if it did not)
  std::string stopped_in;  // the record it stopped in: "chunk", "message", ... or ""
  std::string reason;      // why: "the file ends", "the chunk's CRC does not match", ...
  std::uint64_t bytes_lost = 0;  // from stopped_at to the end of the file
  std::uint64_t chunks = 0;      // complete chunks recovered
  std::uint64_t messages = 0;    // messages recovered
  // One line for a user: "run.mcap: truncated at offset 123456 in a chunk (the file ends);
  // recovered 41 chunks, 10234 messages; 812 KiB lost".
  std::string summary;
};

class Reader {
 public:
  // Opens and checks the file (see above). RecordError if it cannot be read at all.
  explicit Reader(const std::filesystem::path& path, ReaderOptions options = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& profile() const;
  const std::string& library() const;
  const std::map<std::uint16_t, Schema>& schemas() const;
  const std::map<std::uint16_t, Channel>& channels() const;
  // The file's Statistics record, or for a file read linearly, what was recovered.
  const std::optional<Statistics>& statistics() const;
  const std::vector<ChunkIndex>& chunk_indexes() const;
  const std::vector<MetadataRecord>& metadata() const;
  const Recovery& recovery() const;

  // The wanted messages in log-time order (ties in file order). RecordError on a corrupt chunk.
  void for_each_message(const ReadFilter& filter,
                        const std::function<void(const MessageView&)>& visit) const;
  std::vector<RecordedMessage> read_messages(const ReadFilter& filter = {}) const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::record
