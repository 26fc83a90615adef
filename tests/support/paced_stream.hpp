// A stream link of known capacity for benchmarks: wraps one end of a StreamTransport and paces
// both directions to a serial line's byte rate (baud / 10: a start bit, eight data bits and a
// stop bit per byte), as a UART does. A write returns when its last byte has left the line; a
// read hands its bytes over when the last of them would have arrived. The two directions are
// independent (full duplex), each busy for bytes / rate after the previous transfer ends.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "vergence/transport/transport.hpp"

namespace vergence::test {

class PacedStream : public transport::StreamTransport {
 public:
  PacedStream(transport::StreamTransport& inner, double baud)
      : inner_{inner}, bytes_per_second_{baud / 10.0} {}

  double bytes_per_second() const { return bytes_per_second_; }
  std::uint64_t bytes_written() const { return written_; }
  std::uint64_t bytes_read() const { return read_; }

  std::string name() const override { return "paced:" + inner_.name(); }

  transport::IoResult write(std::span<const std::uint8_t> bytes,
                            transport::Duration timeout) override {
    std::lock_guard lock{tx_mutex_};  // one writer on the line at a time
    const transport::IoResult r = inner_.write(bytes, timeout);
    written_ += r.bytes;
    occupy(tx_free_at_, r.bytes);
    return r;
  }

  transport::IoResult read(std::span<std::uint8_t> buffer, transport::Duration timeout) override {
    std::lock_guard lock{rx_mutex_};
    const transport::IoResult r = inner_.read(buffer, timeout);
    read_ += r.bytes;
    occupy(rx_free_at_, r.bytes);
    return r;
  }

 private:
  using Clock = std::chrono::steady_clock;

  // The line is busy for `bytes` after it is next free (or now, if it is idle); sleeps until
  // those bytes are through.
  void occupy(Clock::time_point& free_at, std::size_t bytes) {
    if (bytes == 0) return;
    const auto now = Clock::now();
    free_at = std::max(free_at, now) +
              std::chrono::duration_cast<Clock::duration>(
                  std::chrono::duration<double>(static_cast<double>(bytes) / bytes_per_second_));
    std::this_thread::sleep_until(free_at);
  }

  transport::StreamTransport& inner_;
  double bytes_per_second_;
  std::mutex tx_mutex_;
  std::mutex rx_mutex_;
  Clock::time_point tx_free_at_{};
  Clock::time_point rx_free_at_{};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> read_{0};
};

}  // namespace vergence::test
