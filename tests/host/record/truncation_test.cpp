// A robot that loses power leaves a file cut anywhere. Cut at every offset of a small file and
// at random offsets of a larger one, the reader recovers exactly the messages of the complete
// chunks, reports where it stopped and what was lost, and refuses only a file whose header is
// incomplete — never a crash.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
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

struct Sample {
  Bytes file;
  std::uint64_t header_end = 0;               // magic and header
  std::uint64_t data_end = 0;                 // the end of the Data End record
  std::vector<std::uint64_t> chunk_ends;      // file offset after each chunk record
  std::vector<std::size_t> messages_through;  // messages in the chunks up to and including i
  std::vector<RecordedMessage> messages;      // all of them, in order
};

Sample make_sample(const std::filesystem::path& path, WriterOptions options, std::uint32_t count,
                   std::size_t size_bytes, std::uint32_t seed) {
  std::mt19937 random{seed};
  {
    Writer w{path, options};
    const Bytes text{'u', 'i', 'n', 't', '8', '[', ']', ' ', 'd', '\n'};
    const auto s = w.add_schema("pkg/msg/Blob", "ros2msg", text);
    const auto a = w.add_channel(s, "/a", "cdr");
    const auto b = w.add_channel(s, "/b", "cdr");
    for (std::uint32_t i = 0; i < count; ++i) {
      Bytes data(size_bytes);
      for (auto& d : data)
        d = static_cast<std::uint8_t>(random() % 16);  // compressible, not trivially
      w.write(i % 2 == 0 ? a : b, i, 1000 + i, 1000 + i, data);
    }
    w.close();
  }
  Sample s;
  s.file = test::read_bytes(path);
  const Reader r{path};
  s.messages = r.read_messages();
  // Which messages each chunk holds: read the chunk's time range (log times are unique here).
  std::size_t through = 0;
  for (const auto& c : r.chunk_indexes()) {
    s.chunk_ends.push_back(c.chunk_start_offset + c.chunk_length);
    ReadFilter f;
    f.start_ns = c.message_start_time_ns;
    f.end_ns = c.message_end_time_ns + 1;
    through += r.read_messages(f).size();
    s.messages_through.push_back(through);
  }
  EXPECT_EQ(through, count);
  // The header record begins at 8; its length follows the opcode.
  std::uint64_t header_length = 0;
  for (int i = 0; i < 8; ++i)
    header_length |= std::uint64_t{s.file[9 + static_cast<std::size_t>(i)]} << (8 * i);
  s.header_end = 8 + 9 + header_length;
  s.data_end = 0;
  // The summary starts right after Data End (13 bytes); the footer says where.
  for (int i = 0; i < 8; ++i)
    s.data_end |= std::uint64_t{s.file[s.file.size() - 28 + static_cast<std::size_t>(i)]}
                  << (8 * i);
  return s;
}

// Opens the first `cut` bytes of the sample and checks what the reader makes of them.
void check_cut(const Sample& s, const std::filesystem::path& path, std::size_t cut) {
  SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(s.file.size()));
  test::write_bytes(path, s.file, cut);
  if (cut < s.header_end) {
    try {
      const Reader r{path};
      ADD_FAILURE() << "opened a file without a complete header";
    } catch (const RecordError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
    }
    return;
  }
  const Reader r{path};
  const auto& rec = r.recovery();
  std::size_t complete = 0;
  while (complete < s.chunk_ends.size() && s.chunk_ends[complete] <= cut)
    ++complete;
  const std::size_t expected = complete == 0 ? 0 : s.messages_through[complete - 1];

  if (cut == s.file.size()) {
    EXPECT_TRUE(rec.indexed);
  } else if (cut >= s.data_end) {
    // The data section is whole; only the summary is cut: nothing is lost.
    EXPECT_FALSE(rec.indexed);
    EXPECT_FALSE(rec.truncated);
    EXPECT_EQ(rec.bytes_lost, 0u);
  } else {
    EXPECT_TRUE(rec.truncated);
    EXPECT_LE(rec.stopped_at, cut);
    EXPECT_GE(rec.stopped_at, complete == 0 ? s.header_end : s.chunk_ends[complete - 1]);
    EXPECT_EQ(rec.bytes_lost, cut - rec.stopped_at);
    EXPECT_EQ(rec.chunks, complete);
    EXPECT_EQ(rec.messages, expected);
    EXPECT_THAT(rec.summary, HasSubstr("truncated at offset " + std::to_string(rec.stopped_at)));
    EXPECT_THAT(rec.summary, HasSubstr("recovered " + std::to_string(complete) + " chunks, " +
                                       std::to_string(expected) + " messages"));
  }
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), expected);
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].sequence, s.messages[i].sequence);
    EXPECT_EQ(read[i].topic, s.messages[i].topic);
    EXPECT_EQ(read[i].data, s.messages[i].data);
  }
  if (complete > 0) {  // schemas and channels come before the first chunk
    EXPECT_EQ(r.channels().size(), 2u);
    EXPECT_EQ(r.schemas().size(), 1u);
  }
}

class Truncation : public ::testing::TestWithParam<Compression> {};

TEST_P(Truncation, EveryOffsetOfASmallFile) {
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 120;
  options.sync_every_chunk = false;
  const Sample s = make_sample(dir / "full.mcap", options, 12, 30, 1);
  ASSERT_GE(s.chunk_ends.size(), 4u);
  for (std::size_t cut = 0; cut <= s.file.size(); ++cut)
    check_cut(s, dir / "cut.mcap", cut);
}

TEST_P(Truncation, RandomOffsetsOfALargerFile) {
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 32 * 1024;
  options.sync_every_chunk = false;
  const Sample s = make_sample(dir / "full.mcap", options, 600, 1500, 2);
  ASSERT_GE(s.chunk_ends.size(), 10u);
  std::mt19937_64 random{42};
  for (int i = 0; i < 60; ++i)
    check_cut(s, dir / "cut.mcap", static_cast<std::size_t>(random() % s.file.size()));
  // And exactly at the chunk boundaries, and one byte either side.
  for (const auto end : s.chunk_ends)
    for (const std::uint64_t cut : {end - 1, end, end + 1})
      check_cut(s, dir / "cut.mcap", static_cast<std::size_t>(cut));
}

TEST(Truncation, TheSummaryLineSaysWhereAndHowMuch) {
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.chunk_size = 32 * 1024;
  const Sample s = make_sample(dir / "full.mcap", options, 400, 1500, 3);
  const std::size_t cut = static_cast<std::size_t>(s.chunk_ends[5] + 4000);
  test::write_bytes(dir / "run.mcap", s.file, cut);
  const Reader r{dir / "run.mcap"};
  EXPECT_THAT(r.recovery().summary,
              HasSubstr((dir / "run.mcap").string() + ": truncated at offset "));
  EXPECT_THAT(r.recovery().summary, HasSubstr("in a chunk"));
  EXPECT_THAT(r.recovery().summary, HasSubstr("recovered 6 chunks"));
  EXPECT_THAT(r.recovery().summary, HasSubstr(" lost"));
  EXPECT_EQ(r.recovery().stopped_in, "chunk");
}

TEST(Truncation, ZeroesAfterTheLastChunkEndTheRecovery) {
  // A file system may leave the blocks of a lost write as zeroes, with the file's size intact.
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.chunk_size = 4096;
  const Sample s = make_sample(dir / "full.mcap", options, 100, 200, 4);
  Bytes bytes{s.file.begin(), s.file.begin() + static_cast<std::ptrdiff_t>(s.chunk_ends[2])};
  bytes.resize(bytes.size() + 5000, 0);
  test::write_bytes(dir / "run.mcap", bytes);
  const Reader r{dir / "run.mcap"};
  EXPECT_TRUE(r.recovery().truncated);
  // Cut right after the third chunk (its message indexes are lost too): zeroes from there.
  EXPECT_EQ(r.recovery().stopped_at, s.chunk_ends[2]);
  EXPECT_THAT(r.recovery().reason, HasSubstr("opcode 0"));
  EXPECT_EQ(r.recovery().chunks, 3u);
  EXPECT_EQ(r.read_messages().size(), s.messages_through[2]);
}

INSTANTIATE_TEST_SUITE_P(Compressions, Truncation,
                         ::testing::Values(Compression::none, Compression::zstd, Compression::lz4),
                         test::compression_test_name);

}  // namespace
}  // namespace vergence::record
