#include "vergence/record/writer.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "compression.hpp"
#include "crc.hpp"
#include "file_io.hpp"
#include "records.hpp"
#include "vergence/record/error.hpp"

#ifndef VERGENCE_VERSION_TEXT
#error "VERGENCE_VERSION_TEXT is set by host/record/CMakeLists.txt"
#endif

namespace vergence::record {

using namespace detail;

class Writer::Impl {
 public:
  Impl(const std::filesystem::path& path, WriterOptions options)
      : path_(path),
        options_(std::move(options)),
        out_(path),
        compressor_(options_.compression, options_.zstd_level) {
    if (options_.chunk_size == 0) options_.chunk_size = 1;
    if (options_.library.empty()) options_.library = "vergence " VERGENCE_VERSION_TEXT;
    chunk_records_.reserve(options_.chunk_size + options_.chunk_size / 8);
    std::vector<std::uint8_t> head{kMagic.begin(), kMagic.end()};
    put_header(head, {options_.profile, options_.library});
    emit(head);
    out_.flush();  // the file says what it is from the start
  }

  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::uint8_t> data) {
    usable();
    if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max())
      fail("more than 65535 schemas");
    Schema s;
    s.id = static_cast<std::uint16_t>(schemas_.size() + 1);
    s.name = name;
    s.encoding = encoding;
    s.data.assign(data.begin(), data.end());
    // In the data section right away, outside any chunk: every chunk that follows can be read
    // on its own, and a truncated file keeps its schemas.
    scratch_.clear();
    put_schema(scratch_, s);
    emit(scratch_);
    schemas_.push_back(std::move(s));
    return schemas_.back().id;
  }

  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const Metadata& metadata) {
    usable();
    if (schema_id > schemas_.size())
      fail("channel '" + std::string{topic} + "' names schema " + std::to_string(schema_id) +
           ", which was not added");
    if (channels_.size() > std::numeric_limits<std::uint16_t>::max())
      fail("more than 65536 channels");
    Channel c;
    c.id = static_cast<std::uint16_t>(channels_.size());
    c.schema_id = schema_id;
    c.topic = topic;
    c.message_encoding = message_encoding;
    c.metadata = metadata;
    scratch_.clear();
    put_channel(scratch_, c);
    emit(scratch_);
    channels_.push_back(std::move(c));
    chunk_entries_.emplace_back();
    stats_.channel_message_counts[channels_.back().id] = 0;
    return channels_.back().id;
  }

  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
    usable();
    if (channel_id >= channels_.size())
      fail("a message on channel " + std::to_string(channel_id) + ", which was not added");
    auto& entries = chunk_entries_[channel_id];
    if (entries.empty()) chunk_channels_.push_back(channel_id);
    entries.push_back({log_time_ns, chunk_records_.size()});
    put_message(chunk_records_, {channel_id, sequence, log_time_ns, publish_time_ns, data});

    chunk_start_ns_ = std::min(chunk_start_ns_.value_or(log_time_ns), log_time_ns);
    chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
    stats_.message_start_time_ns = stats_.message_count == 0
                                       ? log_time_ns
                                       : std::min(stats_.message_start_time_ns, log_time_ns);
    stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, log_time_ns);
    ++stats_.message_count;
    ++stats_.channel_message_counts[channel_id];
    if (chunk_records_.size() >= options_.chunk_size) write_chunk();
  }

  void add_metadata(std::string_view name, const Metadata& metadata) {
    usable();
    write_chunk();  // a Metadata record may not sit inside a chunk
    MetadataRecord m{std::string{name}, metadata};
    scratch_.clear();
    put_metadata(scratch_, m);
    metadata_indexes_.push_back({out_.position(), scratch_.size(), m.name});
    emit(scratch_);
    ++stats_.metadata_count;
  }

  void flush() {
    usable();
    write_chunk();
    out_.flush();
  }

  void close() {
    if (closed_) return;
    usable();
    closed_ = true;
    try {
      write_chunk();
      scratch_.clear();
      put_data_end(scratch_, out_.crc());  // the CRC of every byte before this record
      emit(scratch_);
      write_summary();
      out_.sync();
      out_.close();
    } catch (const RecordError&) {
      failed_ = true;
      throw;
    }
  }

  const Statistics& statistics() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw RecordError{path_.string() + ": " + what};
  }
  void usable() const {
    if (failed_) fail("an earlier write failed; the file ends where it did");
    if (closed_) fail("the writer is closed");
  }
  // Every byte of the file goes out through here: a failure leaves the writer unusable rather
  // than half a record behind a later one.
  void emit(std::span<const std::uint8_t> bytes) {
    try {
      out_.write(bytes);
    } catch (const RecordError&) {
      failed_ = true;
      throw;
    }
  }

  // The open chunk, then one Message Index per channel in it (in the order the channels first
  // appeared), then — so that a power cut loses at most the next chunk — flush and sync.
  void write_chunk() {
    if (chunk_records_.empty()) return;
    ChunkFields fields;
    fields.message_start_time_ns = chunk_start_ns_.value_or(0);
    fields.message_end_time_ns = chunk_end_ns_;
    fields.uncompressed_size = chunk_records_.size();
    fields.uncompressed_crc = crc32_of(chunk_records_);
    fields.compression = compression_name(options_.compression);
    const auto compressed = compressor_.compress(chunk_records_);

    ChunkIndex index;
    index.message_start_time_ns = fields.message_start_time_ns;
    index.message_end_time_ns = fields.message_end_time_ns;
    index.chunk_start_offset = out_.position();
    index.compression = fields.compression;
    index.compressed_size = compressed.size();
    index.uncompressed_size = fields.uncompressed_size;

    scratch_.clear();
    put_chunk_prefix(scratch_, fields, compressed.size());
    index.chunk_length = scratch_.size() + compressed.size();
    emit(scratch_);
    emit(compressed);

    const std::uint64_t indexes_start = out_.position();
    scratch_.clear();
    for (const std::uint16_t channel : chunk_channels_) {
      index.message_index_offsets[channel] = indexes_start + scratch_.size();
      put_message_index(scratch_, channel, chunk_entries_[channel]);
      chunk_entries_[channel].clear();
    }
    index.message_index_length = scratch_.size();
    emit(scratch_);
    chunk_indexes_.push_back(std::move(index));
    ++stats_.chunk_count;

    chunk_channels_.clear();
    chunk_records_.clear();
    chunk_start_ns_.reset();
    chunk_end_ns_ = 0;
    try {
      if (options_.sync_every_chunk)
        out_.sync();
      else
        out_.flush();
    } catch (const RecordError&) {
      failed_ = true;
      throw;
    }
  }

  // Schemas, Channels, Statistics, Chunk Indexes, Metadata Indexes — each a group of one
  // opcode — then a Summary Offset per group, then the Footer and the closing magic.
  void write_summary() {
    const std::uint64_t summary_start = out_.position();
    out_.restart_crc();
    std::vector<SummaryOffset> groups;
    const auto group = [&](Opcode opcode, auto&& put_all) {
      const std::uint64_t start = out_.position();
      scratch_.clear();
      put_all();
      if (scratch_.empty()) return;
      emit(scratch_);
      groups.push_back({static_cast<std::uint8_t>(opcode), start, scratch_.size()});
    };
    group(Opcode::schema, [&] {
      for (const auto& s : schemas_)
        put_schema(scratch_, s);
    });
    group(Opcode::channel, [&] {
      for (const auto& c : channels_)
        put_channel(scratch_, c);
    });
    stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
    stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
    group(Opcode::statistics, [&] { put_statistics(scratch_, stats_); });
    group(Opcode::chunk_index, [&] {
      for (const auto& c : chunk_indexes_)
        put_chunk_index(scratch_, c);
    });
    group(Opcode::metadata_index, [&] {
      for (const auto& m : metadata_indexes_)
        put_metadata_index(scratch_, m);
    });

    const std::uint64_t summary_offset_start = out_.position();
    scratch_.clear();
    for (const auto& g : groups)
      put_summary_offset(scratch_, g);
    emit(scratch_);

    // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
    scratch_.clear();
    put_footer(scratch_, {summary_start, summary_offset_start, 0});
    const std::span<const std::uint8_t> footer{scratch_};
    emit(footer.first(footer.size() - 4));
    const std::uint32_t crc = out_.crc();
    std::vector<std::uint8_t> tail;
    ByteWriter w{tail};
    w.u32(crc);
    w.raw(kMagic);
    emit(tail);
  }

  std::filesystem::path path_;
  WriterOptions options_;
  FileOutput out_;
  ChunkCompressor compressor_;
  std::vector<std::uint8_t> scratch_;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics stats_;

  // The open chunk: its records, and per channel (by id) the index entries of its messages.
  std::vector<std::uint8_t> chunk_records_;
  std::vector<std::vector<MessageIndexEntry>> chunk_entries_;
  std::vector<std::uint16_t> chunk_channels_;
  std::optional<std::uint64_t> chunk_start_ns_;
  std::uint64_t chunk_end_ns_ = 0;

  bool closed_ = false;
  bool failed_ = false;
};

Writer::Writer(const std::filesystem::path& path, WriterOptions options)
    : impl_(std::make_unique<Impl>(path, std::move(options))) {}

Writer::~Writer() {
  try {
    if (impl_) impl_->close();
  } catch (const RecordError&) {
    // Nothing to tell from a destructor; close() says it to whoever calls it.
  }
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::span<const std::uint8_t> data) {
  return impl_->add_schema(name, encoding, data);
}
std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, const Metadata& metadata) {
  return impl_->add_channel(schema_id, topic, message_encoding, metadata);
}
void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  impl_->write(channel_id, sequence, log_time_ns, publish_time_ns, data);
}
void Writer::add_metadata(std::string_view name, const Metadata& metadata) {
  impl_->add_metadata(name, metadata);
}
void Writer::flush() {
  impl_->flush();
}
void Writer::close() {
  impl_->close();
}
const Statistics& Writer::statistics() const {
  return impl_->statistics();
}
const std::filesystem::path& Writer::path() const {
  return impl_->path();
}

}  // namespace vergence::record
