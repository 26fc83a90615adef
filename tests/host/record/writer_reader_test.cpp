// The writer and the reader together: what is written is read back, by time range and topic,
// with every compression; the summary says what the file holds; a corrupt CRC is refused with
// the file, the offset and what failed; bad files are refused clearly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "record_test_util.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/writer.hpp"

namespace vergence::record {
namespace {

using test::Bytes;
using ::testing::HasSubstr;

Bytes payload(std::uint32_t i, std::size_t n) {
  Bytes b(n);
  for (std::size_t k = 0; k < n; ++k)
    b[k] = static_cast<std::uint8_t>((i * 31 + k * 7 + (k / 13)) & 0xFF);
  return b;
}

struct Written {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time_ns;
  Bytes data;
};

// Three topics at different rates, sizes from a few bytes to several chunks' worth.
std::vector<Written> write_sample(const std::filesystem::path& path, WriterOptions options) {
  Writer w{path, options};
  const Bytes schema_text{'i', 'n', 't', '3', '2', ' ', 'x', '\n'};
  const auto s = w.add_schema("pkg/msg/A", "ros2msg", schema_text);
  const auto a = w.add_channel(s, "/a", "cdr", {{"offered_qos_profiles", ""}});
  const auto b = w.add_channel(s, "/b", "cdr");
  const auto c = w.add_channel(0, "/c", "raw");
  std::vector<Written> out;
  for (std::uint32_t i = 0; i < 300; ++i) {
    const std::uint64_t t = 1'000'000'000ull + i * 10'000'000ull;
    out.push_back({a, i, t, payload(i, 40)});
    if (i % 3 == 0) out.push_back({b, i / 3, t + 1, payload(i + 1000, 5000)});
    if (i % 50 == 0) out.push_back({c, i / 50, t + 2, payload(i + 2000, 300'000)});
  }
  for (const auto& m : out)
    w.write(m.channel, m.sequence, m.log_time_ns, m.log_time_ns + 5, m.data);
  w.add_metadata("run", {{"scenario", "corridor-round-trip"}, {"seed", "7"}});
  w.close();
  return out;
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageComesBackInLogTimeOrderWithItsChannel) {
  const auto path = test::scratch_dir() / "run.mcap";
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 64 * 1024;
  const auto written = write_sample(path, options);

  const Reader r{path};
  EXPECT_TRUE(r.recovery().indexed);
  EXPECT_FALSE(r.recovery().truncated);
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_THAT(r.library(), HasSubstr("vergence "));
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().at(1).name, "pkg/msg/A");
  EXPECT_EQ(r.schemas().at(1).encoding, "ros2msg");
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.channels().at(0).topic, "/a");
  EXPECT_EQ(r.channels().at(0).metadata.at("offered_qos_profiles"), "");
  EXPECT_EQ(r.channels().at(2).schema_id, 0);
  EXPECT_EQ(r.channels().at(2).message_encoding, "raw");
  ASSERT_TRUE(r.statistics().has_value());
  EXPECT_EQ(r.statistics()->message_count, written.size());
  EXPECT_EQ(r.statistics()->channel_message_counts.at(2), 6u);
  EXPECT_EQ(r.statistics()->chunk_count, r.chunk_indexes().size());
  EXPECT_GT(r.chunk_indexes().size(), 10u);
  for (const auto& c : r.chunk_indexes())
    EXPECT_EQ(c.compression, compression_name(GetParam()));
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].name, "run");
  EXPECT_EQ(r.metadata()[0].metadata.at("seed"), "7");

  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].channel_id, written[i].channel) << i;
    EXPECT_EQ(read[i].sequence, written[i].sequence) << i;
    EXPECT_EQ(read[i].log_time_ns, written[i].log_time_ns) << i;
    EXPECT_EQ(read[i].publish_time_ns, written[i].log_time_ns + 5) << i;
    EXPECT_EQ(read[i].data, written[i].data) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::none, Compression::zstd, Compression::lz4),
                         test::compression_test_name);

TEST(Reader, FiltersByTimeRangeAndTopic) {
  const auto path = test::scratch_dir() / "run.mcap";
  WriterOptions options;
  options.chunk_size = 16 * 1024;
  const auto written = write_sample(path, options);
  const Reader r{path};

  ReadFilter f;
  // [start, end): /c's message at 1.5 s + 2 ns is in, /b's at 1.99 s + 1 ns is out.
  f.start_ns = 1'500'000'002ull;
  f.end_ns = 1'990'000'001ull;
  f.topics = {"/b", "/c"};
  std::vector<const Written*> expected;
  for (const auto& m : written)
    if (m.channel != 0 && m.log_time_ns >= f.start_ns && m.log_time_ns < f.end_ns)
      expected.push_back(&m);
  const auto read = r.read_messages(f);
  ASSERT_EQ(read.size(), expected.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].log_time_ns, expected[i]->log_time_ns);
    EXPECT_EQ(read[i].topic, r.channels().at(expected[i]->channel).topic);
  }
  EXPECT_EQ(read.front().log_time_ns, 1'500'000'002ull);
  EXPECT_EQ(read.front().topic, "/c");
  EXPECT_EQ(read.back().log_time_ns, 1'960'000'001ull);

  f.topics = {"/nothing"};
  EXPECT_TRUE(r.read_messages(f).empty());
  f.topics = {};
  f.start_ns = f.end_ns;
  EXPECT_TRUE(r.read_messages(f).empty());
}

TEST(Reader, MergesChunksThatOverlapInTime) {
  const auto path = test::scratch_dir() / "run.mcap";
  WriterOptions options;
  options.compression = Compression::lz4;
  options.chunk_size = 200;  // a chunk every few messages
  {
    Writer w{path, options};
    const auto a = w.add_channel(0, "/late", "raw");
    const auto b = w.add_channel(0, "/early", "raw");
    // A sink that receives late messages: log times go back and forth across chunks.
    for (std::uint32_t i = 0; i < 40; ++i) {
      w.write(a, i, 100 + 10 * i, 0, payload(i, 50));
      w.write(b, i, 100 + 10 * i - 35, 0, payload(i, 50));
    }
    w.close();
  }
  const Reader r{path};
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), 80u);
  for (std::size_t i = 1; i < read.size(); ++i)
    EXPECT_LE(read[i - 1].log_time_ns, read[i].log_time_ns) << i;
}

TEST(Writer, AFileWithNoMessagesIsValid) {
  const auto path = test::scratch_dir() / "empty.mcap";
  {
    Writer w{path};
    w.add_channel(0, "/never", "raw");
    w.close();
  }
  const Reader r{path};
  EXPECT_TRUE(r.recovery().indexed);
  EXPECT_EQ(r.channels().size(), 1u);
  EXPECT_TRUE(r.chunk_indexes().empty());
  ASSERT_TRUE(r.statistics().has_value());
  EXPECT_EQ(r.statistics()->message_count, 0u);
  EXPECT_EQ(r.statistics()->message_start_time_ns, 0u);
  EXPECT_TRUE(r.read_messages().empty());
  const auto bytes = test::read_bytes(path);
  ASSERT_GT(bytes.size(), 16u);
  EXPECT_TRUE(std::equal(test::kMagicBytes.begin(), test::kMagicBytes.end(), bytes.begin()));
  EXPECT_TRUE(std::equal(test::kMagicBytes.begin(), test::kMagicBytes.end(), bytes.end() - 8));
}

TEST(Writer, ReportsAFullDiskAndAPathItCannotCreateByName) {
  try {
    Writer w{"/dev/full"};
    w.add_channel(0, "/x", "raw");
    w.close();
    ADD_FAILURE() << "writing to /dev/full succeeded";
  } catch (const RecordError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/full"));
    EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
  }
  const auto missing = test::scratch_dir() / "no-such-folder" / "run.mcap";
  try {
    Writer w{missing};
    ADD_FAILURE() << "created " << missing;
  } catch (const RecordError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing.string()));
    EXPECT_THAT(e.what(), HasSubstr("cannot create"));
  }
}

TEST(Writer, RefusesUnknownSchemasAndChannels) {
  const auto path = test::scratch_dir() / "run.mcap";
  Writer w{path};
  EXPECT_THROW(w.add_channel(3, "/x", "cdr"), RecordError);
  const Bytes data{1, 2, 3};
  EXPECT_THROW(w.write(0, 0, 0, 0, data), RecordError);
  w.close();
  EXPECT_THROW(w.add_channel(0, "/x", "cdr"), RecordError);  // closed
}

// --- corrupt files ------------------------------------------------------------------------

// Offset of the first byte of the first chunk's records.
std::uint64_t first_chunk_records(const Reader& r) {
  const auto& c = r.chunk_indexes().at(0);
  return c.chunk_start_offset + c.chunk_length - c.compressed_size;
}

TEST(Reader, RefusesAChunkWhoseCrcDoesNotMatch) {
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.compression = Compression::none;
  options.chunk_size = 4096;
  write_sample(dir / "good.mcap", options);
  auto bytes = test::read_bytes(dir / "good.mcap");
  const std::uint64_t at = first_chunk_records(Reader{dir / "good.mcap"}) + 40;
  bytes[at] ^= 0x20;  // a bit of a message's payload
  test::write_bytes(dir / "bad.mcap", bytes);

  // With the data section's CRC checked at open, the file is refused at once.
  try {
    const Reader r{dir / "bad.mcap"};
    ADD_FAILURE() << "opened a file with a corrupt data section";
  } catch (const RecordError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "bad.mcap").string()));
    EXPECT_THAT(e.what(), HasSubstr("data section's CRC does not match"));
  }
  // Without it, the chunk's own CRC stops the read, naming the chunk's offset.
  ReaderOptions lax;
  lax.verify_data_crc = false;
  const Reader r{dir / "bad.mcap", lax};
  const std::string chunk_at =
      "chunk at offset " + std::to_string(r.chunk_indexes().at(0).chunk_start_offset);
  try {
    (void)r.read_messages();
    ADD_FAILURE() << "read a chunk with a corrupt payload";
  } catch (const RecordError& e) {
    EXPECT_THAT(e.what(), HasSubstr(chunk_at));
    EXPECT_THAT(e.what(), HasSubstr("CRC of its records does not match"));
  }
}

TEST(Reader, RefusesACorruptCompressedChunk) {
  const auto dir = test::scratch_dir();
  for (const auto compression : {Compression::zstd, Compression::lz4}) {
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = 4096;
    write_sample(dir / "good.mcap", options);
    auto bytes = test::read_bytes(dir / "good.mcap");
    const std::uint64_t at = first_chunk_records(Reader{dir / "good.mcap"}) + 30;
    bytes[at] ^= 0xFF;
    test::write_bytes(dir / "bad.mcap", bytes);
    ReaderOptions lax;
    lax.verify_data_crc = false;
    const Reader r{dir / "bad.mcap", lax};
    try {
      (void)r.read_messages();
      ADD_FAILURE() << compression_name(compression) << ": read a corrupt chunk";
    } catch (const RecordError& e) {
      EXPECT_THAT(e.what(), HasSubstr("bad.mcap: chunk at offset"));
    }
  }
}

TEST(Reader, RefusesASummaryWhoseCrcDoesNotMatch) {
  const auto dir = test::scratch_dir();
  write_sample(dir / "good.mcap", {});
  auto bytes = test::read_bytes(dir / "good.mcap");
  // The footer's summary_start is at size - 8 (magic) - 20 (fields) .
  std::uint64_t summary_start = 0;
  for (int i = 0; i < 8; ++i)
    summary_start |= std::uint64_t{bytes[bytes.size() - 28 + static_cast<std::size_t>(i)]}
                     << (8 * i);
  bytes[summary_start + 20] ^= 0x01;
  test::write_bytes(dir / "bad.mcap", bytes);
  try {
    const Reader r{dir / "bad.mcap"};
    ADD_FAILURE() << "opened a file with a corrupt summary";
  } catch (const RecordError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.mcap: offset " + std::to_string(summary_start)));
    EXPECT_THAT(e.what(), HasSubstr("summary's CRC does not match"));
  }
}

TEST(Reader, RefusesFilesWithNothingToRecover) {
  const auto dir = test::scratch_dir();
  const auto refused = [&](const Bytes& bytes, const std::string& why) {
    test::write_bytes(dir / "f.mcap", bytes);
    try {
      const Reader r{dir / "f.mcap"};
      ADD_FAILURE() << "opened: " << why;
    } catch (const RecordError& e) {
      EXPECT_THAT(e.what(), HasSubstr((dir / "f.mcap").string()));
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
  };
  refused({}, "empty");
  refused({0x89, 'M', 'C'}, "shorter than the MCAP magic");
  refused({'<', '?', 'x', 'm', 'l', ' ', 'v', 'e', 'r'}, "not an MCAP recording");
  refused({0x89, 'M', 'C', 'A', 'P', '1', '\r', '\n', 1, 0}, "major version '1'");
  Bytes header_cut = test::kMagicBytes;
  header_cut.insert(header_cut.end(), {1, 30, 0, 0, 0, 0, 0, 0, 0, 4, 0});
  refused(header_cut, "the file ends inside it");
  Bytes not_header = test::kMagicBytes;
  not_header.insert(not_header.end(), {5, 0, 0, 0, 0, 0, 0, 0, 0});
  refused(not_header, "not the header");
  EXPECT_THROW(Reader{dir / "missing.mcap"}, RecordError);
}

}  // namespace
}  // namespace vergence::record
