#include "vergence/record/reader.hpp"

#include <algorithm>
#include <cstdio>
#include <queue>
#include <tuple>

#include "compression.hpp"
#include "crc.hpp"
#include "file_io.hpp"
#include "records.hpp"
#include "vergence/record/error.hpp"

namespace vergence::record {

using namespace detail;

namespace {

std::string hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

std::string amount(std::uint64_t bytes) {
  char text[32];
  if (bytes < 1024)
    std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
  else if (bytes < 1024 * 1024)
    std::snprintf(text, sizeof text, "%.0f KiB", static_cast<double>(bytes) / 1024.0);
  else
    std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

// offset + n fits in a file of `size` bytes (without overflowing).
bool fits(std::uint64_t offset, std::uint64_t n, std::uint64_t size) {
  return offset <= size && n <= size - offset;
}

struct RecordPrefix {
  std::uint8_t opcode = 0;
  std::uint64_t length = 0;
};

RecordPrefix parse_prefix(std::span<const std::uint8_t> bytes) {
  ByteReader r{bytes, "", 0};
  RecordPrefix p;
  p.opcode = r.u8("opcode");
  p.length = r.u64("length");
  return p;
}

// A message found in a chunk (or loose in the data section), waiting for its turn.
struct Pending {
  std::uint64_t log_time_ns = 0;
  std::uint64_t file_order = 0;   // the chunk's offset (or the loose record's)
  std::uint64_t inner_order = 0;  // the offset in the chunk
  MessageFields fields;
  std::shared_ptr<const std::vector<std::uint8_t>> owner;  // the bytes fields.data points into
};

struct LaterFirst {
  bool operator()(const Pending& a, const Pending& b) const {
    return std::tie(a.log_time_ns, a.file_order, a.inner_order) >
           std::tie(b.log_time_ns, b.file_order, b.inner_order);
  }
};

// The wanted channels of a filter.
struct Wanted {
  std::set<std::uint16_t> channels;
  std::uint64_t start_ns = 0;
  std::uint64_t end_ns = 0;
  bool message(const MessageFields& m) const {
    return m.log_time_ns >= start_ns && m.log_time_ns < end_ns && channels.count(m.channel_id) > 0;
  }
};

}  // namespace

class Reader::Impl {
 public:
  Impl(const std::filesystem::path& path, ReaderOptions options)
      : file_(path), options_(options), name_(file_.name()), where_(name_ + ": ") {
    read_start();
    if (!read_through_footer()) read_linearly(data_start_, file_.size(), false);
    describe();
  }

  const Header& header() const { return header_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::optional<Statistics>& statistics() const { return stats_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunks_; }
  const std::vector<MetadataRecord>& metadata() const { return metadata_; }
  const Recovery& recovery() const { return recovery_; }

  void for_each_message(const ReadFilter& filter,
                        const std::function<void(const MessageView&)>& visit) const {
    Wanted wanted;
    wanted.start_ns = filter.start_ns;
    wanted.end_ns = filter.end_ns;
    for (const auto& [id, channel] : channels_)
      if (filter.topics.empty() || filter.topics.count(channel.topic) > 0)
        wanted.channels.insert(id);
    if (wanted.channels.empty() || filter.start_ns >= filter.end_ns) return;

    std::vector<const ChunkIndex*> candidates;
    for (const auto& c : chunks_) {
      if (c.message_end_time_ns < filter.start_ns || c.message_start_time_ns >= filter.end_ns)
        continue;
      if (!c.message_index_offsets.empty() &&
          std::none_of(c.message_index_offsets.begin(), c.message_index_offsets.end(),
                       [&](const auto& e) { return wanted.channels.count(e.first) > 0; }))
        continue;
      candidates.push_back(&c);
    }
    std::sort(candidates.begin(), candidates.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
      return std::tie(a->message_start_time_ns, a->chunk_start_offset) <
             std::tie(b->message_start_time_ns, b->chunk_start_offset);
    });

    // Chunks may overlap in time: a message is handed out once no chunk still to be opened
    // can start before it.
    std::priority_queue<Pending, std::vector<Pending>, LaterFirst> queue;
    for (auto& p : loose_messages(wanted))
      queue.push(std::move(p));
    const auto emit_until = [&](std::uint64_t before_ns) {
      while (!queue.empty() && queue.top().log_time_ns < before_ns) {
        const Pending& p = queue.top();
        visit(MessageView{channels_.at(p.fields.channel_id), p.fields.sequence,
                          p.fields.log_time_ns, p.fields.publish_time_ns, p.fields.data});
        queue.pop();
      }
    };
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      for (auto& p : chunk_messages(*candidates[i], wanted))
        queue.push(std::move(p));
      if (i + 1 < candidates.size()) emit_until(candidates[i + 1]->message_start_time_ns);
    }
    while (!queue.empty()) {
      const Pending& p = queue.top();
      visit(MessageView{channels_.at(p.fields.channel_id), p.fields.sequence, p.fields.log_time_ns,
                        p.fields.publish_time_ns, p.fields.data});
      queue.pop();
    }
  }

 private:
  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
    throw RecordError{where_ + "offset " + std::to_string(offset) + ": " + what};
  }

  // --- opening ----------------------------------------------------------------------------

  // The magic and the Header: without both there is nothing to recover.
  void read_start() {
    const std::uint64_t size = file_.size();
    if (size == 0) throw RecordError{where_ + "the file is empty: not an MCAP recording"};
    if (size < kMagic.size())
      throw RecordError{where_ + std::to_string(size) +
                        " bytes, shorter than the MCAP magic: not an MCAP recording"};
    const auto magic = file_.read(0, kMagic.size());
    if (!std::equal(kMagic.begin(), kMagic.end(), magic.begin())) {
      if (std::equal(kMagic.begin(), kMagic.begin() + 5, magic.begin()))
        throw RecordError{where_ + "MCAP major version '" +
                          std::string(1, static_cast<char>(magic[5])) +
                          "', this reader reads version '0'"};
      std::string bytes;
      for (const auto b : magic) {
        char text[4];
        std::snprintf(text, sizeof text, " %02x", static_cast<unsigned>(b));
        bytes += text;
      }
      throw RecordError{where_ + "not an MCAP recording (the first bytes are" + bytes +
                        ", not the MCAP magic)"};
    }
    const std::uint64_t at = kMagic.size();
    if (size - at < kRecordPrefixBytes)
      fail(at, "the file ends inside the header record: nothing to recover");
    const RecordPrefix p = parse_prefix(file_.read(at, kRecordPrefixBytes));
    if (p.opcode != static_cast<std::uint8_t>(Opcode::header))
      fail(at, "the first record is a " + opcode_name(p.opcode) + ", not the header");
    if (p.length > size - at - kRecordPrefixBytes)
      fail(at, "the header record says " + std::to_string(p.length) + " bytes, " +
                   std::to_string(size - at - kRecordPrefixBytes) +
                   " are left: the file ends inside it, nothing to recover");
    const auto content = file_.read(at + kRecordPrefixBytes, p.length);
    header_ = parse_header(ByteReader{content, where_, at + kRecordPrefixBytes});
    data_start_ = at + kRecordPrefixBytes + p.length;
  }

  // The indexed way. False when the file has no usable Footer or summary (then it is read
  // linearly); a CRC that does not match is an error, not a reason to read around it.
  bool read_through_footer() {
    const std::uint64_t size = file_.size();
    if (size < data_start_ + kFooterRecordBytes + kMagic.size()) {
      linear_reason_ = "the file has no footer";
      return false;
    }
    const std::uint64_t footer_at = size - kMagic.size() - kFooterRecordBytes;
    const auto tail = file_.read(footer_at, kFooterRecordBytes + kMagic.size());
    if (!std::equal(kMagic.begin(), kMagic.end(), tail.end() - 8)) {
      linear_reason_ = "the file does not end with the MCAP magic";
      return false;
    }
    const RecordPrefix p = parse_prefix(tail);
    if (p.opcode != static_cast<std::uint8_t>(Opcode::footer) || p.length != 20) {
      linear_reason_ = "no footer record before the closing magic";
      return false;
    }
    const Footer footer = parse_footer(
        ByteReader{std::span{tail}.subspan(kRecordPrefixBytes, 20), where_, footer_at + 9});
    if (footer.summary_start == 0) {  // complete, but with no summary: read it all
      read_linearly(data_start_, footer_at, true);
      return true;
    }
    if (footer.summary_start < data_start_ + kDataEndRecordBytes ||
        footer.summary_start > footer_at ||
        (footer.summary_offset_start != 0 && (footer.summary_offset_start < footer.summary_start ||
                                              footer.summary_offset_start > footer_at))) {
      linear_reason_ = "the footer's offsets (summary at " + std::to_string(footer.summary_start) +
                       ", summary offsets at " + std::to_string(footer.summary_offset_start) +
                       ") are outside the file";
      return false;
    }

    // The summary's CRC runs from its first byte to the footer's summary_crc field.
    const auto summary = file_.read(footer.summary_start, footer_at - footer.summary_start);
    if (footer.summary_crc != 0) {
      std::uint32_t crc = crc32_of(summary);
      crc = crc32_extend(crc, std::span{tail}.first(kRecordPrefixBytes + 16));
      if (crc != footer.summary_crc)
        fail(footer.summary_start,
             "the summary's CRC does not match: the footer says " + hex32(footer.summary_crc) +
                 ", the bytes from offset " + std::to_string(footer.summary_start) + " to " +
                 std::to_string(footer_at + kRecordPrefixBytes + 16) + " give " + hex32(crc));
    }
    try {
      read_summary(summary, footer.summary_start);
    } catch (const RecordError& e) {
      schemas_.clear();
      channels_.clear();
      chunks_.clear();
      stats_.reset();
      metadata_indexes_.clear();
      linear_reason_ = std::string{"the summary is damaged ("} + e.what() + ")";
      return false;
    }
    check_data_end(footer.summary_start);
    read_indexed_metadata(footer.summary_start);
    recovery_.indexed = true;
    recovery_.stopped_at = size;
    recovery_.chunks = chunks_.size();
    recovery_.messages = stats_ ? stats_->message_count : 0;
    return true;
  }

  void read_summary(std::span<const std::uint8_t> summary, std::uint64_t base) {
    ByteReader r{summary, where_, base};
    while (!r.empty()) {
      const std::uint64_t at = r.offset();
      const std::uint8_t opcode = r.u8("a summary record's opcode");
      const std::uint64_t length = r.u64("a summary record's length");
      ByteReader content{r.bytes(length, "a summary record"), where_, at + kRecordPrefixBytes};
      switch (static_cast<Opcode>(opcode)) {
        case Opcode::schema: {
          Schema s = parse_schema(content);
          if (s.id != 0) schemas_.insert_or_assign(s.id, std::move(s));
          break;
        }
        case Opcode::channel: {
          Channel c = parse_channel(content);
          channels_.insert_or_assign(c.id, std::move(c));
          break;
        }
        case Opcode::statistics:
          stats_ = parse_statistics(content);
          break;
        case Opcode::chunk_index:
          chunks_.push_back(parse_chunk_index(content));
          break;
        case Opcode::metadata_index:
          metadata_indexes_.push_back(parse_metadata_index(content));
          break;
        default:  // summary offsets, attachment indexes, what a later version adds
          break;
      }
    }
  }

  // Data End closes the data section; its CRC covers every byte before it.
  void check_data_end(std::uint64_t summary_start) {
    const std::uint64_t at = summary_start - kDataEndRecordBytes;
    const auto bytes = file_.read(at, kDataEndRecordBytes);
    const RecordPrefix p = parse_prefix(bytes);
    if (p.opcode != static_cast<std::uint8_t>(Opcode::data_end) || p.length != 4)
      fail(at, "no data end record before the summary (found a " + opcode_name(p.opcode) + ")");
    const std::uint32_t expected =
        parse_data_end(ByteReader{std::span{bytes}.subspan(kRecordPrefixBytes), where_, at + 9});
    if (expected == 0 || !options_.verify_data_crc) return;
    const std::uint32_t crc = crc_of_range(0, at);
    if (crc != expected)
      fail(at, "the data section's CRC does not match: the data end record says " +
                   hex32(expected) + ", the bytes from offset 0 to " + std::to_string(at) +
                   " give " + hex32(crc));
  }

  void read_indexed_metadata(std::uint64_t summary_start) {
    for (const auto& m : metadata_indexes_) {
      if (m.length < kRecordPrefixBytes || !fits(m.offset, m.length, summary_start))
        fail(m.offset, "metadata index '" + m.name + "' points outside the data section");
      const auto bytes = file_.read(m.offset, m.length);
      const RecordPrefix p = parse_prefix(bytes);
      if (p.opcode != static_cast<std::uint8_t>(Opcode::metadata) ||
          p.length != m.length - kRecordPrefixBytes)
        fail(m.offset, "metadata index '" + m.name + "' points at a " + opcode_name(p.opcode) +
                           " of " + std::to_string(p.length) + " bytes");
      metadata_.push_back(parse_metadata(
          ByteReader{std::span{bytes}.subspan(kRecordPrefixBytes), where_, m.offset + 9}));
    }
  }

  std::uint32_t crc_of_range(std::uint64_t begin, std::uint64_t n) const {
    return crc32_extend_range(0, begin, n);
  }

  // --- the linear way ---------------------------------------------------------------------

  // Record by record from `begin` to `end`, keeping every complete one, until the data section
  // ends (Data End, or a Footer) or a record is cut short or damaged.
  void read_linearly(std::uint64_t begin, std::uint64_t end, bool complete) {
    std::uint32_t crc = crc_of_range(0, begin);
    std::uint64_t at = begin;
    const auto stop = [&](const std::string& in, const std::string& reason) {
      recovery_.truncated = true;
      recovery_.stopped_at = at;
      recovery_.stopped_in = in;
      recovery_.reason = reason;
    };
    while (true) {
      if (at == end) {
        if (!complete) stop("", "the file ends after the last complete record");
        recovery_.stopped_at = at;
        break;
      }
      if (end - at < kRecordPrefixBytes) {
        stop("", "the file ends inside a record's opcode and length");
        break;
      }
      const auto prefix_bytes = file_.read(at, kRecordPrefixBytes);
      const RecordPrefix p = parse_prefix(prefix_bytes);
      const std::string kind = opcode_name(p.opcode);
      if (p.opcode == 0) {
        stop("", "opcode 0 is no record (zeroes where a record should begin)");
        break;
      }
      if (p.length > end - at - kRecordPrefixBytes) {
        stop(kind, "the record says " + std::to_string(p.length) + " bytes, " +
                       std::to_string(end - at - kRecordPrefixBytes) + " are left");
        break;
      }
      const std::uint64_t content_at = at + kRecordPrefixBytes;
      const auto op = static_cast<Opcode>(p.opcode);
      if (op == Opcode::footer) {  // a footer with no data end before it: the data are complete
        recovery_.stopped_at = at;
        break;
      }
      if (op == Opcode::data_end) {
        const auto content = file_.read(content_at, p.length);
        const std::uint32_t expected = parse_data_end(ByteReader{content, where_, content_at});
        if (expected != 0 && options_.verify_data_crc && expected != crc)
          fail(at, "the data section's CRC does not match: the data end record says " +
                       hex32(expected) + ", the bytes from offset 0 to " + std::to_string(at) +
                       " give " + hex32(crc));
        recovery_.stopped_at = at + kRecordPrefixBytes + p.length;
        break;
      }
      const bool keep = op == Opcode::chunk || op == Opcode::schema || op == Opcode::channel ||
                        op == Opcode::message || op == Opcode::metadata;
      if (keep) {
        const auto content = file_.read(content_at, p.length);
        try {
          take_linear_record(op, content, at);
        } catch (const RecordError& e) {
          stop(kind, std::string{"the record is damaged: "} + e.what());
          break;
        }
        crc = crc32_extend(crc, prefix_bytes);
        crc = crc32_extend(crc, content);
      } else {  // message indexes, attachments, opcodes of a later version: skipped
        crc = crc32_extend(crc, prefix_bytes);
        crc = crc32_extend_range(crc, content_at, p.length);
      }
      at = content_at + p.length;
    }
    // Only data that were cut off count as lost; a damaged summary after a complete data
    // section loses nothing the summary did not repeat.
    if (recovery_.truncated) recovery_.bytes_lost = file_.size() - recovery_.stopped_at;
    if (!recovery_.truncated) recovery_.reason = linear_reason_;
    stats_ = linear_stats_;
    stats_->schema_count = static_cast<std::uint16_t>(schemas_.size());
    stats_->channel_count = static_cast<std::uint32_t>(channels_.size());
    stats_->chunk_count = static_cast<std::uint32_t>(chunks_.size());
    stats_->metadata_count = static_cast<std::uint32_t>(metadata_.size());
    recovery_.chunks = chunks_.size();
    recovery_.messages = linear_stats_.message_count;
  }

  std::uint32_t crc32_extend_range(std::uint32_t crc, std::uint64_t begin, std::uint64_t n) const {
    constexpr std::uint64_t kBlock = 1 << 20;
    std::vector<std::uint8_t> block(static_cast<std::size_t>(std::min(n, kBlock)));
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(kBlock, n - done);
      file_.read_into(begin + done, std::span{block}.first(static_cast<std::size_t>(k)));
      crc = crc32_extend(crc, std::span{block}.first(static_cast<std::size_t>(k)));
      done += k;
    }
    return crc;
  }

  // One complete record of the data section, read linearly. RecordError if it is damaged.
  void take_linear_record(Opcode op, std::span<const std::uint8_t> content, std::uint64_t at) {
    const ByteReader r{content, where_, at + kRecordPrefixBytes};
    switch (op) {
      case Opcode::schema:
        add_schema(parse_schema(r));
        break;
      case Opcode::channel:
        add_channel(parse_channel(r), at);
        break;
      case Opcode::message: {
        const MessageFields m = parse_message(r);
        count_message(m, at);
        loose_.push_back({at, content.size()});
        break;
      }
      case Opcode::metadata:
        metadata_.push_back(parse_metadata(r));
        break;
      case Opcode::chunk:
        take_linear_chunk(r, at, content.size());
        break;
      default:
        break;
    }
  }

  void add_schema(Schema s) {
    if (s.id != 0) schemas_.try_emplace(s.id, std::move(s));
  }
  void add_channel(Channel c, std::uint64_t at) {
    if (c.schema_id != 0 && schemas_.count(c.schema_id) == 0)
      fail(at, "channel '" + c.topic + "' names schema " + std::to_string(c.schema_id) +
                   ", which no schema record before it defines");
    channels_.try_emplace(c.id, std::move(c));
  }
  void count_message(const MessageFields& m, std::uint64_t at) {
    if (channels_.count(m.channel_id) == 0)
      fail(at, "a message on channel " + std::to_string(m.channel_id) +
                   ", which no channel record before it defines");
    auto& s = linear_stats_;
    s.message_start_time_ns =
        s.message_count == 0 ? m.log_time_ns : std::min(s.message_start_time_ns, m.log_time_ns);
    s.message_end_time_ns = std::max(s.message_end_time_ns, m.log_time_ns);
    ++s.message_count;
    ++s.channel_message_counts[m.channel_id];
  }

  // A complete chunk: decompressed, its CRC checked, every record in it read; kept with an
  // index of its own (no message indexes: it is scanned when read).
  void take_linear_chunk(ByteReader r, std::uint64_t at, std::uint64_t content_size) {
    const ChunkFields fields = parse_chunk(r);
    const auto records = decompress_checked(fields, at);
    const std::string inner = chunk_where(at);
    ByteReader in{records, inner, 0};
    ChunkIndex index;
    bool any = false;
    // A chunk is kept whole or not at all: what a damaged one counted is taken back.
    const Statistics before = linear_stats_;
    try {
      while (!in.empty()) {
        const std::uint64_t record_at = in.offset();
        const std::uint8_t opcode = in.u8("a record's opcode");
        const std::uint64_t length = in.u64("a record's length");
        const ByteReader content{in.bytes(length, "a record"), inner, record_at + 9};
        switch (static_cast<Opcode>(opcode)) {
          case Opcode::schema:
            add_schema(parse_schema(content));
            break;
          case Opcode::channel:
            add_channel(parse_channel(content), at);
            break;
          case Opcode::message: {
            const MessageFields m = parse_message(content);
            count_message(m, at);
            index.message_start_time_ns =
                any ? std::min(index.message_start_time_ns, m.log_time_ns) : m.log_time_ns;
            index.message_end_time_ns = std::max(index.message_end_time_ns, m.log_time_ns);
            any = true;
            break;
          }
          default:
            break;
        }
      }
    } catch (const RecordError&) {
      linear_stats_ = before;
      throw;
    }
    index.chunk_start_offset = at;
    index.chunk_length = kRecordPrefixBytes + content_size;
    index.compression = fields.compression;
    index.compressed_size = fields.records.size();
    index.uncompressed_size = fields.uncompressed_size;
    chunks_.push_back(std::move(index));
  }

  std::string chunk_where(std::uint64_t at) const {
    return name_ + ": chunk at offset " + std::to_string(at) + ", uncompressed ";
  }

  std::vector<std::uint8_t> decompress_checked(const ChunkFields& fields, std::uint64_t at) const {
    const auto compression = compression_from_name(fields.compression);
    const std::string where = name_ + ": chunk at offset " + std::to_string(at) + ": ";
    if (!compression)
      throw RecordError{where + "compression '" + fields.compression +
                        "' is not one this reader knows (zstd, lz4 or none)"};
    auto records = decompress_chunk(*compression, fields.records, fields.uncompressed_size,
                                    options_.max_chunk_bytes, where);
    if (fields.uncompressed_crc != 0) {
      const std::uint32_t crc = crc32_of(records);
      if (crc != fields.uncompressed_crc)
        throw RecordError{where + "the CRC of its records does not match: the chunk says " +
                          hex32(fields.uncompressed_crc) + ", its records give " + hex32(crc)};
    }
    return records;
  }

  // --- reading messages -------------------------------------------------------------------

  std::vector<Pending> loose_messages(const Wanted& wanted) const {
    std::vector<Pending> out;
    for (const auto& [at, length] : loose_) {
      auto owner = std::make_shared<const std::vector<std::uint8_t>>(
          file_.read(at + kRecordPrefixBytes, length));
      const MessageFields m = parse_message(ByteReader{*owner, where_, at + kRecordPrefixBytes});
      if (!wanted.message(m)) continue;
      out.push_back({m.log_time_ns, at, 0, m, std::move(owner)});
    }
    return out;
  }

  std::vector<Pending> chunk_messages(const ChunkIndex& c, const Wanted& wanted) const {
    const std::uint64_t at = c.chunk_start_offset;
    if (c.chunk_length < kRecordPrefixBytes || !fits(at, c.chunk_length, file_.size()))
      fail(at, "a chunk index points outside the file (" + std::to_string(c.chunk_length) +
                   " bytes at offset " + std::to_string(at) + ", the file has " +
                   std::to_string(file_.size()) + ")");
    const auto record = file_.read(at, c.chunk_length);
    const RecordPrefix p = parse_prefix(record);
    if (p.opcode != static_cast<std::uint8_t>(Opcode::chunk) ||
        p.length != c.chunk_length - kRecordPrefixBytes)
      fail(at, "a chunk index points at a " + opcode_name(p.opcode) + " of " +
                   std::to_string(p.length) + " bytes, not a chunk of " +
                   std::to_string(c.chunk_length - kRecordPrefixBytes));
    const ChunkFields fields = parse_chunk(
        ByteReader{std::span{record}.subspan(kRecordPrefixBytes), where_, at + kRecordPrefixBytes});
    const auto owner =
        std::make_shared<const std::vector<std::uint8_t>>(decompress_checked(fields, at));
    const std::string inner = chunk_where(at);
    const std::span<const std::uint8_t> records{*owner};

    std::vector<Pending> out;
    const auto take = [&](std::uint64_t offset, std::optional<std::uint16_t> expected_channel) {
      ByteReader r{records, inner, 0};
      if (offset > records.size()) r.fail("a message index points past the chunk's end");
      (void)r.bytes(offset, "records before the message");
      const std::uint8_t opcode = r.u8("a record's opcode");
      const std::uint64_t length = r.u64("a record's length");
      const ByteReader content{r.bytes(length, "a record"), inner, offset + kRecordPrefixBytes};
      if (opcode != static_cast<std::uint8_t>(Opcode::message)) {
        if (expected_channel)
          fail(at, "a message index points at a " + opcode_name(opcode) + " in the chunk");
        return length;
      }
      const MessageFields m = parse_message(content);
      if (expected_channel && m.channel_id != *expected_channel)
        fail(at, "the message index of channel " + std::to_string(*expected_channel) +
                     " points at a message of channel " + std::to_string(m.channel_id));
      if (channels_.count(m.channel_id) == 0)
        fail(at, "a message on channel " + std::to_string(m.channel_id) +
                     ", which no channel record defines");
      if (wanted.message(m)) out.push_back({m.log_time_ns, at, offset, m, owner});
      return length;
    };

    if (c.message_index_offsets.empty()) {  // no index: every record of the chunk
      for (std::uint64_t offset = 0; offset < records.size();)
        offset += kRecordPrefixBytes + take(offset, std::nullopt);
      return out;
    }
    std::vector<MessageIndexEntry> entries;
    for (const auto& [channel, index_at] : c.message_index_offsets) {
      if (wanted.channels.count(channel) == 0) continue;
      if (!fits(index_at, kRecordPrefixBytes, file_.size()))
        fail(index_at,
             "the message index of channel " + std::to_string(channel) + " is outside the file");
      const RecordPrefix ip = parse_prefix(file_.read(index_at, kRecordPrefixBytes));
      if (ip.opcode != static_cast<std::uint8_t>(Opcode::message_index) ||
          !fits(index_at + kRecordPrefixBytes, ip.length, file_.size()))
        fail(index_at, "the chunk index points at a " + opcode_name(ip.opcode) + " of " +
                           std::to_string(ip.length) + " bytes, not a message index");
      const auto content = file_.read(index_at + kRecordPrefixBytes, ip.length);
      const std::uint16_t id =
          parse_message_index(ByteReader{content, where_, index_at + kRecordPrefixBytes}, entries);
      if (id != channel)
        fail(index_at, "the chunk index says this is the message index of channel " +
                           std::to_string(channel) + ", it says " + std::to_string(id));
      for (const auto& e : entries)
        if (e.log_time_ns >= wanted.start_ns && e.log_time_ns < wanted.end_ns)
          take(e.offset, channel);
    }
    return out;
  }

  void describe() {
    auto& r = recovery_;
    std::string counts =
        std::to_string(r.chunks) + " chunks, " + std::to_string(r.messages) + " messages";
    if (r.indexed) {
      r.summary = where_ + "complete; " + counts;
    } else if (!r.truncated) {
      r.summary = where_ + "read from the start" +
                  (linear_reason_.empty() ? std::string{} : " (" + linear_reason_ + ")") + "; " +
                  counts;
    } else {
      r.summary = where_ + "truncated at offset " + std::to_string(r.stopped_at) +
                  (r.stopped_in.empty() ? std::string{} : " in a " + r.stopped_in) + " (" +
                  r.reason + "); recovered " + counts + "; " + amount(r.bytes_lost) + " lost";
    }
  }

  FileInput file_;
  ReaderOptions options_;
  std::string name_;
  std::string where_;  // "run.mcap: ", the start of every error
  Header header_;
  std::uint64_t data_start_ = 0;
  std::string linear_reason_;

  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> stats_;
  std::vector<ChunkIndex> chunks_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<MetadataRecord> metadata_;
  Recovery recovery_;

  // Read linearly: what was counted, and messages found outside chunks (offset, content size).
  Statistics linear_stats_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> loose_;
};

Reader::Reader(const std::filesystem::path& path, ReaderOptions options)
    : impl_(std::make_unique<Impl>(path, options)) {}
Reader::~Reader() = default;

const std::string& Reader::profile() const {
  return impl_->header().profile;
}
const std::string& Reader::library() const {
  return impl_->header().library;
}
const std::map<std::uint16_t, Schema>& Reader::schemas() const {
  return impl_->schemas();
}
const std::map<std::uint16_t, Channel>& Reader::channels() const {
  return impl_->channels();
}
const std::optional<Statistics>& Reader::statistics() const {
  return impl_->statistics();
}
const std::vector<ChunkIndex>& Reader::chunk_indexes() const {
  return impl_->chunk_indexes();
}
const std::vector<MetadataRecord>& Reader::metadata() const {
  return impl_->metadata();
}
const Recovery& Reader::recovery() const {
  return impl_->recovery();
}

void Reader::for_each_message(const ReadFilter& filter,
                              const std::function<void(const MessageView&)>& visit) const {
  impl_->for_each_message(filter, visit);
}

std::vector<RecordedMessage> Reader::read_messages(const ReadFilter& filter) const {
  std::vector<RecordedMessage> out;
  for_each_message(filter, [&](const MessageView& m) {
    out.push_back({m.channel.id,
                   m.channel.topic,
                   m.sequence,
                   m.log_time_ns,
                   m.publish_time_ns,
                   {m.data.begin(), m.data.end()}});
  });
  return out;
}

}  // namespace vergence::record
