#include "vergence/topics/bus.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <fstream>
#include <iterator>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "vergence/topics/names.hpp"

namespace {

namespace topics = vergence::topics;

topics::Log log_line(std::uint32_t n) {
  topics::Log m;
  m.stamp = topics::Time::from_seconds(n * 0.05);
  m.msg = std::to_string(n);
  m.line = n;
  return m;
}

// Keeps what it received (topic and the Log's line number).
class Collect : public topics::Sink {
 public:
  std::string name() const override { return "collect"; }
  bool wants(std::string_view topic) const override { return topic != topics::topic::kLeftImage; }
  void receive(const topics::Message& m) override {
    std::lock_guard lock{mutex};
    topics_seen.push_back(m.topic);
    if (const auto* l = m.get<topics::Log>()) lines.push_back(l->line);
  }
  void close() override { ++closes; }

  std::mutex mutex;
  std::vector<std::string> topics_seen;
  std::vector<std::uint32_t> lines;
  int closes = 0;
};

TEST(Bus, InlineSinkReceivesEveryMessageInOrderBeforePublishReturns) {
  topics::Bus bus;
  auto sink = std::make_shared<Collect>();
  bus.attach_inline(sink);
  for (std::uint32_t i = 0; i < 5; ++i) {
    bus.publish(topics::topic::kLog, log_line(i));
    ASSERT_EQ(sink->lines.size(), i + 1) << "delivered inline, before publish() returned";
  }
  topics::ActiveStep step;
  step.header.stamp = topics::Time::from_seconds(1.5);
  bus.publish(topics::topic::kSlamStep, step);
  EXPECT_EQ(sink->lines, (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(sink->topics_seen.back(), topics::topic::kSlamStep);
  bus.close();
  EXPECT_EQ(sink->closes, 1);
  bus.close();
  EXPECT_EQ(sink->closes, 1) << "close() is idempotent";
  bus.publish(topics::topic::kLog, log_line(9));
  EXPECT_EQ(sink->lines.size(), 5U) << "nothing is delivered after close()";
  const auto stats = bus.stats();
  ASSERT_EQ(stats.size(), 1U);
  EXPECT_EQ(stats[0].received, 6U);
  EXPECT_EQ(stats[0].dropped, 0U);
  EXPECT_FALSE(stats[0].queued);
}

TEST(Bus, MessageCarriesItsStampAndRosType) {
  topics::Bus bus;
  struct Last : topics::Sink {
    std::string name() const override { return "last"; }
    void receive(const topics::Message& m) override { last = m; }
    topics::Message last;
  };
  auto sink = std::make_shared<Last>();
  bus.attach_inline(sink);
  topics::PoseWithCovarianceStamped pose;
  pose.header.stamp = {12, 500'000'000};
  bus.publish(topics::topic::kSlamPose, pose);
  EXPECT_EQ(sink->last.stamp, (topics::Time{12, 500'000'000}));
  EXPECT_EQ(sink->last.ros_type(), "geometry_msgs/msg/PoseWithCovarianceStamped");
  EXPECT_NE(sink->last.get<topics::PoseWithCovarianceStamped>(), nullptr);
  EXPECT_EQ(sink->last.get<topics::Odometry>(), nullptr);
  topics::TFMessage tf;
  tf.transforms.resize(1);
  tf.transforms[0].header.stamp = {3, 7};
  bus.publish(topics::topic::kTf, tf);
  EXPECT_EQ(sink->last.stamp, (topics::Time{3, 7})) << "a TFMessage is stamped by its transforms";
}

TEST(Bus, TopicsNoSinkWantsAreNotWanted) {
  topics::Bus bus;
  EXPECT_FALSE(bus.wanted(topics::topic::kLog)) << "no sink: nothing is wanted";
  auto sink = std::make_shared<Collect>();
  bus.attach_inline(sink);
  EXPECT_TRUE(bus.wanted(topics::topic::kLog));
  EXPECT_FALSE(bus.wanted(topics::topic::kLeftImage));
  topics::Image image;
  bus.publish(topics::topic::kLeftImage, image);
  EXPECT_TRUE(sink->topics_seen.empty());
}

// A queued sink that holds its first receive() until released.
class Stalled : public topics::Sink {
 public:
  std::string name() const override { return "stalled"; }
  void receive(const topics::Message& m) override {
    std::unique_lock lock{mutex};
    if (const auto* l = m.get<topics::Log>()) lines.push_back(l->line);
    entered = true;
    changed.notify_all();
    changed.wait(lock, [this] { return released; });
  }
  void close() override {
    std::lock_guard lock{mutex};
    closed_after = lines.size();
  }
  void wait_entered() {
    std::unique_lock lock{mutex};
    changed.wait(lock, [this] { return entered; });
  }
  void release() {
    std::lock_guard lock{mutex};
    released = true;
    changed.notify_all();
  }

  std::mutex mutex;
  std::condition_variable changed;
  bool entered = false, released = false;
  std::vector<std::uint32_t> lines;
  std::size_t closed_after = 0;
};

TEST(Bus, StalledQueuedSinkDropsItsOldestAndNeverBlocksThePublisher) {
  topics::Bus bus;
  auto fast = std::make_shared<Collect>();
  auto slow = std::make_shared<Stalled>();
  bus.attach_inline(fast);
  bus.attach_queued(slow, 10);
  bus.publish(topics::topic::kLog, log_line(0));
  slow->wait_entered();  // the sink's thread now sits in receive(#0)
  // While it is stalled, the publisher goes on: 99 more messages, none of them waits (a
  // blocking publish would never return here, since the sink is released only afterwards).
  for (std::uint32_t i = 1; i < 100; ++i)
    bus.publish(topics::topic::kLog, log_line(i));
  EXPECT_EQ(fast->lines.size(), 100U) << "the other sink got everything";
  slow->release();
  bus.close();
  // The queue of 10 kept the newest: #90..#99; #1..#89 were dropped and counted.
  std::vector<std::uint32_t> expected{0};
  for (std::uint32_t i = 90; i < 100; ++i)
    expected.push_back(i);
  EXPECT_EQ(slow->lines, expected);
  EXPECT_EQ(slow->closed_after, expected.size()) << "close() after everything queued was received";
  const auto stats = bus.stats();
  ASSERT_EQ(stats.size(), 2U);
  EXPECT_TRUE(stats[1].queued);
  EXPECT_EQ(stats[1].capacity, 10U);
  EXPECT_EQ(stats[1].received, 11U);
  EXPECT_EQ(stats[1].dropped, 89U);
}

TEST(Bus, CloseDeliversEverythingAQueuedSinkStillHolds) {
  topics::Bus bus;
  auto sink = std::make_shared<Collect>();
  bus.attach_queued(sink, 1000);
  for (std::uint32_t i = 0; i < 500; ++i)
    bus.publish(topics::topic::kLog, log_line(i));
  bus.close();
  ASSERT_EQ(sink->lines.size(), 500U);
  for (std::uint32_t i = 0; i < 500; ++i)
    ASSERT_EQ(sink->lines[i], i) << "in order";
  EXPECT_EQ(sink->closes, 1);
}

TEST(Bus, SinkThatThrowsIsDetachedAndTheOthersGoOn) {
  struct Broken : topics::Sink {
    std::string name() const override { return "broken"; }
    void receive(const topics::Message&) override {
      ++calls;
      throw std::runtime_error{"disk full"};
    }
    int calls = 0;
  };
  for (const bool queued : {false, true}) {
    SCOPED_TRACE(queued ? "queued" : "inline");
    topics::Bus bus;
    auto broken = std::make_shared<Broken>();
    auto good = std::make_shared<Collect>();
    if (queued)
      bus.attach_queued(broken, 16);
    else
      bus.attach_inline(broken);
    bus.attach_inline(good);
    for (std::uint32_t i = 0; i < 3; ++i)
      bus.publish(topics::topic::kLog, log_line(i));
    bus.close();
    EXPECT_EQ(broken->calls, 1) << "no message after the first failure";
    EXPECT_EQ(good->lines.size(), 3U);
    const auto stats = bus.stats();
    EXPECT_NE(stats[0].error.find("disk full"), std::string::npos) << stats[0].error;
    EXPECT_NE(stats[0].error.find("/rosout"), std::string::npos) << "names the topic";
    EXPECT_TRUE(stats[1].error.empty());
  }
}

TEST(Bus, PublishersOnSeveralThreadsKeepTheirOwnOrder) {
  topics::Bus bus;
  auto sink = std::make_shared<Collect>();
  bus.attach_queued(sink, 100000);
  std::vector<std::thread> publishers;
  for (std::uint32_t p = 0; p < 4; ++p)
    publishers.emplace_back([&bus, p] {
      for (std::uint32_t i = 0; i < 1000; ++i)
        bus.publish(topics::topic::kLog, log_line(p * 10000 + i));
    });
  for (auto& t : publishers)
    t.join();
  bus.close();
  ASSERT_EQ(sink->lines.size(), 4000U);
  std::uint32_t next[4] = {0, 0, 0, 0};
  for (const std::uint32_t l : sink->lines) {
    const std::uint32_t p = l / 10000;
    ASSERT_EQ(l % 10000, next[p]++) << "publisher " << p;
  }
}

TEST(Docs, TopicsMdHasARowForEveryTopic) {
  std::ifstream in{std::string{VERGENCE_SOURCE_DIR} + "/docs/topics.md"};
  ASSERT_TRUE(in.good());
  const std::string doc{std::istreambuf_iterator<char>{in}, {}};
  for (const std::string_view t : topics::topic::kAll)
    EXPECT_NE(doc.find("`" + std::string{t} + "`"), std::string::npos)
        << t << " not in docs/topics.md";
}

TEST(Time, FromSecondsRoundsToTheNanosecondAndCarries) {
  EXPECT_EQ(topics::Time::from_seconds(0.0), (topics::Time{0, 0}));
  EXPECT_EQ(topics::Time::from_seconds(148.25), (topics::Time{148, 250'000'000}));
  EXPECT_EQ(topics::Time::from_seconds(0.05), (topics::Time{0, 50'000'000}));
  EXPECT_EQ(topics::Time::from_seconds(2.9999999999), (topics::Time{3, 0}));
  EXPECT_DOUBLE_EQ(topics::Time::from_seconds(12.345).seconds(), 12.345);
}

}  // namespace
