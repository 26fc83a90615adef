// Files built by hand, byte by byte, with what our writer never writes: records of unknown
// opcodes (a later version's, an application's) in the data section, inside a chunk and in the
// summary; a message outside any chunk; no summary at all; fields appended to a known record.
// The reader skips what it does not know, as the spec asks, and reads the rest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "record_test_util.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"

namespace vergence::record {
namespace {

using test::Bytes;
using test::Enc;

struct HandFile {
  Bytes bytes;
  std::uint64_t chunk_start = 0;
  std::uint64_t chunk_length = 0;
  std::uint64_t index_start = 0;
  std::uint64_t index_length = 0;
  std::uint64_t records_size = 0;
};

// The data section, up to and including Data End (CRC 0: not available).
HandFile data_section() {
  HandFile f;
  Enc e;
  e.raw(test::kMagicBytes);
  e.record(0x01, Enc{}.str("ros2").str("by hand").b);
  e.record(0x80, {1, 2, 3});  // an application's record
  e.record(0x03, Enc{}.u16(1).str("pkg/msg/X").str("ros2msg").str("int32 a\n").b);
  e.record(0x04, Enc{}.u16(5).u16(1).str("/x").str("cdr").u32(0).b);
  e.record(0x05, Enc{}.u16(5).u32(0).u64(10).u64(10).u8(0xAA).b);  // outside any chunk

  Enc records;
  records.record(0x81, {9, 9});  // unknown, inside the chunk: 11 bytes
  records.record(0x05, Enc{}.u16(5).u32(1).u64(20).u64(21).u8(0xBB).b);
  f.records_size = records.b.size();
  f.chunk_start = e.b.size();
  e.record(0x06, Enc{}
                     .u64(20)
                     .u64(20)
                     .u64(records.b.size())
                     .u32(0)  // no CRC
                     .str("")
                     .u64(records.b.size())
                     .raw(records.b)
                     .b);
  f.chunk_length = e.b.size() - f.chunk_start;
  f.index_start = e.b.size();
  e.record(0x07, Enc{}.u16(5).u32(16).u64(20).u64(11).b);
  f.index_length = e.b.size() - f.index_start;
  e.record(0x0F, Enc{}.u32(0).b);
  f.bytes = std::move(e.b);
  return f;
}

TEST(HandBuilt, AFileWithNoSummaryIsReadFromTheStartSkippingUnknownRecords) {
  HandFile f = data_section();
  Enc e{std::move(f.bytes)};
  e.record(0x02, Enc{}.u64(0).u64(0).u32(0).b);
  e.raw(test::kMagicBytes);
  const auto path = test::scratch_dir() / "hand.mcap";
  test::write_bytes(path, e.b);

  const Reader r{path};
  EXPECT_FALSE(r.recovery().indexed);
  EXPECT_FALSE(r.recovery().truncated);
  EXPECT_EQ(r.library(), "by hand");
  ASSERT_EQ(r.channels().count(5), 1u);
  EXPECT_EQ(r.channels().at(5).topic, "/x");
  EXPECT_EQ(r.schemas().at(1).name, "pkg/msg/X");
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].log_time_ns, 10u);
  EXPECT_EQ(read[0].data, Bytes{0xAA});
  EXPECT_EQ(read[1].log_time_ns, 20u);
  EXPECT_EQ(read[1].publish_time_ns, 21u);
  EXPECT_EQ(read[1].sequence, 1u);
  EXPECT_EQ(read[1].data, Bytes{0xBB});
}

TEST(HandBuilt, TheIndexedReaderSkipsUnknownSummaryRecordsAndAppendedFields) {
  HandFile f = data_section();
  Enc e{std::move(f.bytes)};
  const std::uint64_t summary_start = e.b.size();
  e.record(0x03, Enc{}.u16(1).str("pkg/msg/X").str("ros2msg").str("int32 a\n").b);
  e.record(0x04, Enc{}.u16(5).u16(1).str("/x").str("cdr").u32(0).b);
  e.record(0x90, {7, 7, 7, 7});  // unknown in the summary
  e.record(0x08, Enc{}
                     .u64(20)
                     .u64(20)
                     .u64(f.chunk_start)
                     .u64(f.chunk_length)
                     .u32(10)
                     .u16(5)
                     .u64(f.index_start)
                     .u64(f.index_length)
                     .str("")
                     .u64(f.records_size)
                     .u64(f.records_size)
                     .u32(0xDEADBEEF)  // a field a later version appends
                     .b);
  e.record(0x02, Enc{}.u64(summary_start).u64(0).u32(0).b);
  e.raw(test::kMagicBytes);
  const auto path = test::scratch_dir() / "hand.mcap";
  test::write_bytes(path, e.b);

  const Reader r{path};
  EXPECT_TRUE(r.recovery().indexed);
  ASSERT_EQ(r.chunk_indexes().size(), 1u);
  EXPECT_EQ(r.chunk_indexes()[0].message_index_offsets.at(5), f.index_start);
  // Through the index only the chunk's message is found; the spec says a message outside
  // chunks is not indexed.
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].data, Bytes{0xBB});
  EXPECT_FALSE(r.statistics().has_value());  // the file has no Statistics record
}

TEST(HandBuilt, AMessageIndexPointingElsewhereIsAnError) {
  HandFile f = data_section();
  // Point the message index at offset 0 of the chunk (the unknown record), not the message.
  f.bytes[f.index_start + 9 + 2 + 4 + 8] = 0;
  Enc e{std::move(f.bytes)};
  const std::uint64_t summary_start = e.b.size();
  e.record(0x04, Enc{}.u16(5).u16(0).str("/x").str("cdr").u32(0).b);
  e.record(0x08, Enc{}
                     .u64(20)
                     .u64(20)
                     .u64(f.chunk_start)
                     .u64(f.chunk_length)
                     .u32(10)
                     .u16(5)
                     .u64(f.index_start)
                     .u64(f.index_length)
                     .str("")
                     .u64(f.records_size)
                     .u64(f.records_size)
                     .b);
  e.record(0x02, Enc{}.u64(summary_start).u64(0).u32(0).b);
  e.raw(test::kMagicBytes);
  const auto path = test::scratch_dir() / "hand.mcap";
  test::write_bytes(path, e.b);
  const Reader r{path};
  try {
    (void)r.read_messages();
    ADD_FAILURE() << "followed a message index to a record that is not a message";
  } catch (const RecordError& err) {
    EXPECT_THAT(err.what(), ::testing::HasSubstr("message index points at a opcode 0x81"));
  }
}

}  // namespace
}  // namespace vergence::record
