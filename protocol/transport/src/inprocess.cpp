#include "vergence/transport/inprocess.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace vergence::transport {
namespace {

// One direction of a link: a bounded queue of T with a closed flag.
template <class T>
struct Channel {
  std::mutex mutex;
  std::condition_variable readable;
  std::condition_variable writable;
  std::deque<T> items;
  bool closed = false;
};

template <class T>
struct Shared {
  Channel<T> to_a;
  Channel<T> to_b;
};

// Waits on `cv` until `ready()` or the timeout. A zero (or negative) timeout asks only what is
// there now: it returns at once, without the timed wait, which even when already expired costs
// a futex system call and a trip through the scheduler (a lockstep simulation polls the link
// this way thousands of times a simulated second).
template <class Ready>
bool wait_ready(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, Duration timeout,
                Ready ready) {
  if (ready()) return true;
  if (timeout <= Duration::zero()) return false;
  return cv.wait_for(lock, timeout, ready);
}

template <class T>
void close_channel(Channel<T>& channel) {
  {
    std::lock_guard lock{channel.mutex};
    channel.closed = true;
  }
  channel.readable.notify_all();
  channel.writable.notify_all();
}

class InProcessFrameEnd final : public FrameTransport {
 public:
  InProcessFrameEnd(std::shared_ptr<Shared<CanFrame>> shared, bool is_a, InProcessOptions options)
      : shared_{std::move(shared)}, is_a_{is_a}, options_{options} {}
  ~InProcessFrameEnd() override {
    close_channel(tx());
    close_channel(rx());
  }

  std::string name() const override { return is_a_ ? "inproc:a" : "inproc:b"; }
  std::size_t max_payload() const override { return options_.max_payload; }

  IoStatus send(const CanFrame& frame, Duration timeout) override {
    if (frame.size > options_.max_payload || (frame.fd && !is_valid_fd_size(frame.size)) ||
        (!frame.fd && frame.size > CanFrame::kMaxClassic)) {
      set_last_error("frame " + to_string(frame) + " does not fit this link (max payload " +
                     std::to_string(options_.max_payload) + ")");
      return IoStatus::error;
    }
    auto& ch = tx();
    std::unique_lock lock{ch.mutex};
    const bool room = wait_ready(ch.writable, lock, timeout, [&] {
      return ch.closed || ch.items.size() < options_.queue_frames;
    });
    if (ch.closed) return IoStatus::disconnected;
    if (!room) {
      update_stats([](LinkStats& s) { ++s.tx_queue_full; });
      return IoStatus::queue_full;
    }
    CanFrame copy = frame;
    copy.rx_timestamp = SteadyClock::now().time_since_epoch();
    ch.items.push_back(copy);
    lock.unlock();
    ch.readable.notify_one();
    update_stats([&](LinkStats& s) {
      ++s.frames_sent;
      s.bytes_sent += frame.size;
    });
    return IoStatus::ok;
  }

  IoStatus receive(CanFrame& frame, Duration timeout) override {
    auto& ch = rx();
    std::unique_lock lock{ch.mutex};
    wait_ready(ch.readable, lock, timeout, [&] { return ch.closed || !ch.items.empty(); });
    if (ch.items.empty()) return ch.closed ? IoStatus::disconnected : IoStatus::timeout;
    frame = ch.items.front();
    ch.items.pop_front();
    lock.unlock();
    ch.writable.notify_one();
    update_stats([&](LinkStats& s) {
      ++s.frames_received;
      s.bytes_received += frame.size;
    });
    return IoStatus::ok;
  }

 private:
  Channel<CanFrame>& tx() { return is_a_ ? shared_->to_b : shared_->to_a; }
  Channel<CanFrame>& rx() { return is_a_ ? shared_->to_a : shared_->to_b; }

  std::shared_ptr<Shared<CanFrame>> shared_;
  bool is_a_;
  InProcessOptions options_;
};

class InProcessStreamEnd final : public StreamTransport {
 public:
  InProcessStreamEnd(std::shared_ptr<Shared<std::uint8_t>> shared, bool is_a,
                     InProcessOptions options)
      : shared_{std::move(shared)}, is_a_{is_a}, options_{options} {}
  ~InProcessStreamEnd() override {
    close_channel(tx());
    close_channel(rx());
  }

  std::string name() const override { return is_a_ ? "inproc-stream:a" : "inproc-stream:b"; }

  IoResult write(std::span<const std::uint8_t> bytes, Duration timeout) override {
    const Deadline deadline{timeout};
    auto& ch = tx();
    std::size_t done = 0;
    std::unique_lock lock{ch.mutex};
    while (done < bytes.size()) {
      const bool room = wait_ready(ch.writable, lock, deadline.remaining(), [&] {
        return ch.closed || ch.items.size() < options_.queue_bytes;
      });
      if (ch.closed) return finish_write(done, IoStatus::disconnected);
      if (!room) return finish_write(done, IoStatus::timeout);
      const std::size_t n = std::min(bytes.size() - done, options_.queue_bytes - ch.items.size());
      const auto first = bytes.begin() + static_cast<std::ptrdiff_t>(done);
      ch.items.insert(ch.items.end(), first, first + static_cast<std::ptrdiff_t>(n));
      done += n;
      ch.readable.notify_one();
    }
    return finish_write(done, IoStatus::ok);
  }

  IoResult read(std::span<std::uint8_t> buffer, Duration timeout) override {
    if (buffer.empty()) return {IoStatus::ok, 0};
    auto& ch = rx();
    std::unique_lock lock{ch.mutex};
    wait_ready(ch.readable, lock, timeout, [&] { return ch.closed || !ch.items.empty(); });
    if (ch.items.empty()) return {ch.closed ? IoStatus::disconnected : IoStatus::timeout, 0};
    const std::size_t n = std::min(buffer.size(), ch.items.size());
    std::copy_n(ch.items.begin(), n, buffer.begin());
    ch.items.erase(ch.items.begin(), ch.items.begin() + static_cast<std::ptrdiff_t>(n));
    lock.unlock();
    ch.writable.notify_one();
    update_stats([&](LinkStats& s) { s.bytes_received += n; });
    return {IoStatus::ok, n};
  }

 private:
  IoResult finish_write(std::size_t done, IoStatus status) {
    update_stats([&](LinkStats& s) { s.bytes_sent += done; });
    return {status, done};
  }
  Channel<std::uint8_t>& tx() { return is_a_ ? shared_->to_b : shared_->to_a; }
  Channel<std::uint8_t>& rx() { return is_a_ ? shared_->to_a : shared_->to_b; }

  std::shared_ptr<Shared<std::uint8_t>> shared_;
  bool is_a_;
  InProcessOptions options_;
};

}  // namespace

InProcessFramePair make_in_process_frame_pair(InProcessOptions options) {
  auto shared = std::make_shared<Shared<CanFrame>>();
  return {std::make_unique<InProcessFrameEnd>(shared, true, options),
          std::make_unique<InProcessFrameEnd>(shared, false, options)};
}

InProcessStreamPair make_in_process_stream_pair(InProcessOptions options) {
  auto shared = std::make_shared<Shared<std::uint8_t>>();
  return {std::make_unique<InProcessStreamEnd>(shared, true, options),
          std::make_unique<InProcessStreamEnd>(shared, false, options)};
}

}  // namespace vergence::transport
