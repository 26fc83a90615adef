// The TopicWriter records the stream with ROS 2's conventions: a schema per type named by its
// ROS 2 type with the ros2msg text of host/topics, channels in "cdr", and each message's CDR —
// which decodes back to the same message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <variant>

#include "record_test_util.hpp"
#include "sample_messages.hpp"
#include "vergence/record/error.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/topic_writer.hpp"
#include "vergence/topics/cdr.hpp"
#include "vergence/topics/schema.hpp"

namespace vergence::record {
namespace {

TEST(TopicWriter, RecordsEveryTypeWithItsRosSchemaAndCdr) {
  const auto path = test::scratch_dir() / "topics.mcap";
  const auto samples = test::sample_messages();
  {
    Writer w{path};
    TopicWriter topics{w};
    std::uint64_t t = 1'000;
    for (const auto& s : samples) {
      topics::Message m{s.topic, topics::Time{}, std::make_shared<topics::Payload>(s.payload)};
      m.stamp.sec = 5;
      topics.write(m, t++);
    }
    w.close();
  }
  const Reader r{path};
  // Two images on two topics share one schema.
  EXPECT_EQ(r.schemas().size(), samples.size() - 1);
  EXPECT_EQ(r.channels().size(), samples.size());
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& channel = r.channels().at(read[i].channel_id);
    EXPECT_EQ(channel.topic, samples[i].topic);
    EXPECT_EQ(channel.message_encoding, "cdr");
    EXPECT_EQ(read[i].publish_time_ns, 5'000'000'000u);
    EXPECT_EQ(read[i].log_time_ns, 1'000 + i);
    const auto& schema = r.schemas().at(channel.schema_id);
    EXPECT_EQ(schema.encoding, "ros2msg");
    std::visit(
        [&](const auto& original) {
          using T = std::decay_t<decltype(original)>;
          SCOPED_TRACE(std::string{T::kRosType});
          EXPECT_EQ(schema.name, T::kRosType);
          const std::string text = topics::ros2msg_schema<T>();
          EXPECT_EQ(std::string(schema.data.begin(), schema.data.end()), text);
          // The bytes decode, and the decoded message encodes to the same bytes again.
          const T decoded = topics::cdr_decode<T>(read[i].data);
          EXPECT_EQ(topics::cdr_encode(decoded), topics::cdr_encode(original));
          EXPECT_EQ(read[i].data, topics::cdr_encode(original));
        },
        samples[i].payload);
  }
}

TEST(TopicWriter, CountsSequencesPerTopicAndKeepsOneTypePerTopic) {
  const auto path = test::scratch_dir() / "topics.mcap";
  {
    Writer w{path};
    TopicWriter topics{w};
    topics::Log log;
    for (int i = 0; i < 3; ++i)
      topics.write("/rosout", log, 10 + static_cast<std::uint64_t>(i));
    topics.write("/other", log, 20);
    try {
      topics.write("/rosout", topics::JointState{}, 30);
      ADD_FAILURE() << "a second type on /rosout";
    } catch (const RecordError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("'/rosout' carries rcl_interfaces/msg/Log"));
    }
    w.close();
  }
  const Reader r{path};
  EXPECT_EQ(r.schemas().size(), 1u);
  const auto read = r.read_messages();
  ASSERT_EQ(read.size(), 4u);
  EXPECT_EQ(read[0].sequence, 0u);
  EXPECT_EQ(read[2].sequence, 2u);
  EXPECT_EQ(read[3].topic, "/other");
  EXPECT_EQ(read[3].sequence, 0u);
}

// A channel's metadata (the headlink frames' catalogue) is given before its first message and
// is in the file's Channel record; once the channel is written it is refused.
TEST(TopicWriter, GivesAChannelTheMetadataSetBeforeItsFirstMessage) {
  const auto path = test::scratch_dir() / "channel-metadata.mcap";
  {
    Writer w{path};
    TopicWriter topics{w};
    topics.set_channel_metadata("/headlink/frames", {{"schema_hash", "0x0badcafe"}});
    topics.write("/headlink/frames", topics::HeadlinkFrame{}, 10);
    topics.write("/rosout", topics::Log{}, 11);
    try {
      topics.set_channel_metadata("/rosout", {{"late", "yes"}});
      ADD_FAILURE() << "metadata of a channel already written";
    } catch (const RecordError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("before its first message"));
    }
    w.close();
  }
  const Reader r{path};
  std::map<std::string, Metadata> by_topic;
  for (const auto& [id, c] : r.channels())
    by_topic[c.topic] = c.metadata;
  EXPECT_EQ(by_topic.at("/headlink/frames").at("schema_hash"), "0x0badcafe");
  EXPECT_TRUE(by_topic.at("/rosout").empty());
}

}  // namespace
}  // namespace vergence::record
