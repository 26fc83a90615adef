#include "vergence/topics/bus.hpp"

#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <thread>
#include <utility>

namespace vergence::topics {

Time Time::from_seconds(double t_s) {
  const double whole = std::floor(t_s);
  auto nanosec = static_cast<std::int64_t>(std::llround((t_s - whole) * 1e9));
  auto sec = static_cast<std::int64_t>(whole);
  if (nanosec >= 1'000'000'000) {
    ++sec;
    nanosec -= 1'000'000'000;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nanosec)};
}

SharedBytes SharedBytes::copy_of(const std::uint8_t* bytes, std::size_t n) {
  auto buffer = std::make_shared<const std::vector<std::uint8_t>>(bytes, bytes + n);
  SharedBytes out;
  out.data = buffer->data();
  out.size = buffer->size();
  out.owner = std::move(buffer);
  return out;
}

std::string_view Message::ros_type() const {
  if (!payload) return {};
  return std::visit([](const auto& m) -> std::string_view { return m.kRosType; }, *payload);
}

// One attached sink and its counters. Inline delivery runs under the bus's mutex.
class Bus::Attached {
 public:
  explicit Attached(std::shared_ptr<Sink> sink) : sink_{std::move(sink)} {
    stats_.name = sink_->name();
  }
  virtual ~Attached() = default;

  bool wants(std::string_view topic) const { return !failed() && sink_->wants(topic); }
  virtual void deliver(const Message& m) { receive(m); }
  virtual void finish() { close_sink(); }
  virtual SinkStats stats() const {
    std::lock_guard lock{stats_mutex_};
    return stats_;
  }

 protected:
  bool failed() const {
    std::lock_guard lock{stats_mutex_};
    return !stats_.error.empty();
  }
  void receive(const Message& m) {
    if (failed()) return;
    try {
      sink_->receive(m);
      std::lock_guard lock{stats_mutex_};
      ++stats_.received;
    } catch (const std::exception& e) {
      fail(std::string{"receive("} + m.topic + "): " + e.what());
    } catch (...) {
      fail("receive(" + m.topic + "): an exception that is not a std::exception");
    }
  }
  void close_sink() {
    try {
      sink_->close();
    } catch (const std::exception& e) {
      fail(std::string{"close(): "} + e.what());
    } catch (...) {
      fail("close(): an exception that is not a std::exception");
    }
  }
  void fail(std::string why) {
    std::lock_guard lock{stats_mutex_};
    if (stats_.error.empty()) stats_.error = std::move(why);
  }

  std::shared_ptr<Sink> sink_;
  mutable std::mutex stats_mutex_;
  SinkStats stats_;
};

// A sink on a thread of its own behind a bounded queue that drops its oldest message when full.
class Bus::Queued final : public Bus::Attached {
 public:
  Queued(std::shared_ptr<Sink> sink, std::size_t capacity) : Attached{std::move(sink)} {
    stats_.queued = true;
    stats_.capacity = capacity == 0 ? 1 : capacity;
    worker_ = std::thread{[this] { run(); }};
  }
  ~Queued() override { finish(); }

  void deliver(const Message& m) override {
    {
      std::lock_guard lock{queue_mutex_};
      if (stopping_) return;
      if (queue_.size() >= stats_.capacity) {
        queue_.pop_front();
        std::lock_guard s{stats_mutex_};
        ++stats_.dropped;
      }
      queue_.push_back(m);
    }
    ready_.notify_one();
  }

  void finish() override {
    {
      std::lock_guard lock{queue_mutex_};
      stopping_ = true;
    }
    ready_.notify_one();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void run() {
    for (;;) {
      Message m;
      {
        std::unique_lock lock{queue_mutex_};
        ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (queue_.empty()) break;  // stopping, and everything delivered
        m = std::move(queue_.front());
        queue_.pop_front();
      }
      receive(m);
    }
    close_sink();
  }

  std::mutex queue_mutex_;
  std::condition_variable ready_;
  std::deque<Message> queue_;
  bool stopping_ = false;
  std::thread worker_;
};

Bus::Bus() = default;

Bus::~Bus() {
  close();
}

void Bus::attach_inline(std::shared_ptr<Sink> sink) {
  std::lock_guard lock{mutex_};
  if (!closed_) sinks_.push_back(std::make_unique<Attached>(std::move(sink)));
}

void Bus::attach_queued(std::shared_ptr<Sink> sink, std::size_t capacity) {
  std::lock_guard lock{mutex_};
  if (!closed_) sinks_.push_back(std::make_unique<Queued>(std::move(sink), capacity));
}

bool Bus::wanted(std::string_view topic) const {
  std::lock_guard lock{mutex_};
  if (closed_) return false;
  for (const auto& s : sinks_)
    if (s->wants(topic)) return true;
  return false;
}

void Bus::publish_payload(std::string_view topic, Time stamp,
                          std::shared_ptr<const Payload> payload) {
  std::lock_guard lock{mutex_};
  if (closed_) return;
  Message m{std::string{topic}, stamp, std::move(payload)};
  for (const auto& s : sinks_)
    if (s->wants(m.topic)) s->deliver(m);
}

void Bus::close() {
  std::lock_guard lock{mutex_};
  if (closed_) return;
  closed_ = true;
  for (const auto& s : sinks_)
    s->finish();
}

std::vector<SinkStats> Bus::stats() const {
  std::lock_guard lock{mutex_};
  std::vector<SinkStats> out;
  out.reserve(sinks_.size());
  for (const auto& s : sinks_)
    out.push_back(s->stats());
  return out;
}

}  // namespace vergence::topics
