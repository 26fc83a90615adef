#include "records.hpp"

#include <string>

namespace vergence::record::detail {

namespace {

void put_string_map(ByteWriter& w, const Metadata& m) {
  const std::size_t at = w.begin_length32();
  for (const auto& [key, value] : m) {
    w.string(key);
    w.string(value);
  }
  w.end_length32(at);
}

Metadata parse_string_map(ByteReader& r, std::string_view field) {
  ByteReader m = r.length32(field);
  Metadata out;
  while (!m.empty()) {
    std::string key = m.string("a key of the map");
    out.insert_or_assign(std::move(key), m.string("a value of the map"));
  }
  return out;
}

}  // namespace

std::size_t begin_record(ByteWriter& w, Opcode opcode) {
  w.u8(static_cast<std::uint8_t>(opcode));
  const std::size_t at = w.size();
  w.u64(0);
  return at;
}

void end_record(std::vector<std::uint8_t>& out, std::size_t at) {
  const std::uint64_t n = out.size() - at - 8;
  for (std::size_t i = 0; i < 8; ++i)
    out[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
}

void put_header(std::vector<std::uint8_t>& out, const Header& h) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::header);
  w.string(h.profile);
  w.string(h.library);
  end_record(out, at);
}

void put_footer(std::vector<std::uint8_t>& out, const Footer& f) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::footer);
  w.u64(f.summary_start);
  w.u64(f.summary_offset_start);
  w.u32(f.summary_crc);
  end_record(out, at);
}

void put_schema(std::vector<std::uint8_t>& out, const Schema& s) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::schema);
  w.u16(s.id);
  w.string(s.name);
  w.string(s.encoding);
  w.u32(static_cast<std::uint32_t>(s.data.size()));
  w.raw(s.data);
  end_record(out, at);
}

void put_channel(std::vector<std::uint8_t>& out, const Channel& c) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::channel);
  w.u16(c.id);
  w.u16(c.schema_id);
  w.string(c.topic);
  w.string(c.message_encoding);
  put_string_map(w, c.metadata);
  end_record(out, at);
}

void put_message(std::vector<std::uint8_t>& out, const MessageFields& m) {
  ByteWriter w{out};
  w.u8(static_cast<std::uint8_t>(Opcode::message));
  w.u64(2 + 4 + 8 + 8 + m.data.size());
  w.u16(m.channel_id);
  w.u32(m.sequence);
  w.u64(m.log_time_ns);
  w.u64(m.publish_time_ns);
  w.raw(m.data);
}

void put_chunk_prefix(std::vector<std::uint8_t>& out, const ChunkFields& c,
                      std::uint64_t compressed_size) {
  ByteWriter w{out};
  w.u8(static_cast<std::uint8_t>(Opcode::chunk));
  w.u64(8 + 8 + 8 + 4 + 4 + c.compression.size() + 8 + compressed_size);
  w.u64(c.message_start_time_ns);
  w.u64(c.message_end_time_ns);
  w.u64(c.uncompressed_size);
  w.u32(c.uncompressed_crc);
  w.string(c.compression);
  w.u64(compressed_size);
}

void put_message_index(std::vector<std::uint8_t>& out, std::uint16_t channel_id,
                       std::span<const MessageIndexEntry> entries) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::message_index);
  w.u16(channel_id);
  const auto array = w.begin_length32();
  for (const auto& e : entries) {
    w.u64(e.log_time_ns);
    w.u64(e.offset);
  }
  w.end_length32(array);
  end_record(out, at);
}

void put_chunk_index(std::vector<std::uint8_t>& out, const ChunkIndex& c) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::chunk_index);
  w.u64(c.message_start_time_ns);
  w.u64(c.message_end_time_ns);
  w.u64(c.chunk_start_offset);
  w.u64(c.chunk_length);
  const auto map = w.begin_length32();
  for (const auto& [channel, offset] : c.message_index_offsets) {
    w.u16(channel);
    w.u64(offset);
  }
  w.end_length32(map);
  w.u64(c.message_index_length);
  w.string(c.compression);
  w.u64(c.compressed_size);
  w.u64(c.uncompressed_size);
  end_record(out, at);
}

void put_statistics(std::vector<std::uint8_t>& out, const Statistics& s) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::statistics);
  w.u64(s.message_count);
  w.u16(s.schema_count);
  w.u32(s.channel_count);
  w.u32(s.attachment_count);
  w.u32(s.metadata_count);
  w.u32(s.chunk_count);
  w.u64(s.message_start_time_ns);
  w.u64(s.message_end_time_ns);
  const auto map = w.begin_length32();
  for (const auto& [channel, count] : s.channel_message_counts) {
    w.u16(channel);
    w.u64(count);
  }
  w.end_length32(map);
  end_record(out, at);
}

void put_metadata(std::vector<std::uint8_t>& out, const MetadataRecord& m) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::metadata);
  w.string(m.name);
  put_string_map(w, m.metadata);
  end_record(out, at);
}

void put_metadata_index(std::vector<std::uint8_t>& out, const MetadataIndex& m) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::metadata_index);
  w.u64(m.offset);
  w.u64(m.length);
  w.string(m.name);
  end_record(out, at);
}

void put_summary_offset(std::vector<std::uint8_t>& out, const SummaryOffset& s) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::summary_offset);
  w.u8(s.group_opcode);
  w.u64(s.group_start);
  w.u64(s.group_length);
  end_record(out, at);
}

void put_data_end(std::vector<std::uint8_t>& out, std::uint32_t data_section_crc) {
  ByteWriter w{out};
  const auto at = begin_record(w, Opcode::data_end);
  w.u32(data_section_crc);
  end_record(out, at);
}

Header parse_header(ByteReader r) {
  Header h;
  h.profile = r.string("the header's profile");
  h.library = r.string("the header's library");
  return h;
}

Footer parse_footer(ByteReader r) {
  Footer f;
  f.summary_start = r.u64("the footer's summary_start");
  f.summary_offset_start = r.u64("the footer's summary_offset_start");
  f.summary_crc = r.u32("the footer's summary_crc");
  return f;
}

Schema parse_schema(ByteReader r) {
  Schema s;
  s.id = r.u16("a schema's id");
  s.name = r.string("a schema's name");
  s.encoding = r.string("a schema's encoding");
  const std::uint32_t n = r.u32("a schema's data length");
  const auto data = r.bytes(n, "a schema's data");
  s.data.assign(data.begin(), data.end());
  return s;
}

Channel parse_channel(ByteReader r) {
  Channel c;
  c.id = r.u16("a channel's id");
  c.schema_id = r.u16("a channel's schema_id");
  c.topic = r.string("a channel's topic");
  c.message_encoding = r.string("a channel's message_encoding");
  c.metadata = parse_string_map(r, "a channel's metadata");
  return c;
}

MessageFields parse_message(ByteReader r) {
  MessageFields m;
  m.channel_id = r.u16("a message's channel_id");
  m.sequence = r.u32("a message's sequence");
  m.log_time_ns = r.u64("a message's log_time");
  m.publish_time_ns = r.u64("a message's publish_time");
  m.data = r.rest();
  return m;
}

ChunkFields parse_chunk(ByteReader r) {
  ChunkFields c;
  c.message_start_time_ns = r.u64("a chunk's message_start_time");
  c.message_end_time_ns = r.u64("a chunk's message_end_time");
  c.uncompressed_size = r.u64("a chunk's uncompressed_size");
  c.uncompressed_crc = r.u32("a chunk's uncompressed_crc");
  c.compression = r.string("a chunk's compression");
  const std::uint64_t n = r.u64("a chunk's records length");
  c.records = r.bytes(n, "a chunk's records");
  return c;
}

std::uint16_t parse_message_index(ByteReader r, std::vector<MessageIndexEntry>& entries) {
  const std::uint16_t channel = r.u16("a message index's channel_id");
  ByteReader a = r.length32("a message index's records");
  if (a.remaining() % 16 != 0)
    a.fail("a message index's records take " + std::to_string(a.remaining()) +
           " bytes, not a multiple of 16");
  entries.clear();
  entries.reserve(a.remaining() / 16);
  while (!a.empty()) {
    MessageIndexEntry e;
    e.log_time_ns = a.u64("a message index's log_time");
    e.offset = a.u64("a message index's offset");
    entries.push_back(e);
  }
  return channel;
}

ChunkIndex parse_chunk_index(ByteReader r) {
  ChunkIndex c;
  c.message_start_time_ns = r.u64("a chunk index's message_start_time");
  c.message_end_time_ns = r.u64("a chunk index's message_end_time");
  c.chunk_start_offset = r.u64("a chunk index's chunk_start_offset");
  c.chunk_length = r.u64("a chunk index's chunk_length");
  ByteReader m = r.length32("a chunk index's message_index_offsets");
  while (!m.empty()) {
    const std::uint16_t channel = m.u16("a channel id of message_index_offsets");
    c.message_index_offsets.insert_or_assign(channel, m.u64("an offset of message_index_offsets"));
  }
  c.message_index_length = r.u64("a chunk index's message_index_length");
  c.compression = r.string("a chunk index's compression");
  c.compressed_size = r.u64("a chunk index's compressed_size");
  c.uncompressed_size = r.u64("a chunk index's uncompressed_size");
  return c;
}

Statistics parse_statistics(ByteReader r) {
  Statistics s;
  s.message_count = r.u64("the statistics' message_count");
  s.schema_count = r.u16("the statistics' schema_count");
  s.channel_count = r.u32("the statistics' channel_count");
  s.attachment_count = r.u32("the statistics' attachment_count");
  s.metadata_count = r.u32("the statistics' metadata_count");
  s.chunk_count = r.u32("the statistics' chunk_count");
  s.message_start_time_ns = r.u64("the statistics' message_start_time");
  s.message_end_time_ns = r.u64("the statistics' message_end_time");
  ByteReader m = r.length32("the statistics' channel_message_counts");
  while (!m.empty()) {
    const std::uint16_t channel = m.u16("a channel id of channel_message_counts");
    s.channel_message_counts.insert_or_assign(channel, m.u64("a count of channel_message_counts"));
  }
  return s;
}

MetadataRecord parse_metadata(ByteReader r) {
  MetadataRecord m;
  m.name = r.string("a metadata record's name");
  m.metadata = parse_string_map(r, "a metadata record's map");
  return m;
}

MetadataIndex parse_metadata_index(ByteReader r) {
  MetadataIndex m;
  m.offset = r.u64("a metadata index's offset");
  m.length = r.u64("a metadata index's length");
  m.name = r.string("a metadata index's name");
  return m;
}

std::uint32_t parse_data_end(ByteReader r) {
  return r.u32("the data end's data_section_crc");
}

}  // namespace vergence::record::detail
