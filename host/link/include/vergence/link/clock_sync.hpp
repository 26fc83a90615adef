// The mapping between the head controller's clock and the host's, from NTP-like exchanges
// (TimeSyncRequest/Response): for each exchange with host send time t0, node receive time t1,
// node transmit time t2 and host receive time t3,
//   offset = ((t1 - t0) + (t2 - t3)) / 2      (node minus host, at host time (t0 + t3) / 2)
//   delay  = (t3 - t0) - (t2 - t1)            (round trip on the wire)
// A least-squares line through the recent offsets (those whose delay is near the smallest seen,
// as queueing only ever adds delay) gives the offset now and the drift of the node's clock.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

namespace vergence::link {

struct ClockSyncOptions {
  std::size_t window = 32;         // exchanges kept for the fit
  double delay_tolerance_us = 50;  // samples with delay > min delay + this are not used
};

class ClockSync {
 public:
  explicit ClockSync(ClockSyncOptions options = {}) : options_{options} {}

  void add(std::uint64_t t0_host_us, std::uint64_t t1_node_us, std::uint64_t t2_node_us,
           std::uint64_t t3_host_us);
  void reset() { samples_.clear(); }

  bool valid() const { return !samples_.empty(); }
  std::size_t samples() const { return samples_.size(); }
  // node − host (µs) at host time `host_us`.
  double offset_us(double host_us) const;
  // Drift of the node clock against the host's, in parts per million (node faster = positive).
  double drift_ppm() const;
  double node_from_host_us(double host_us) const { return host_us + offset_us(host_us); }
  double host_from_node_us(double node_us) const;
  // The full 64-bit node time of a 32-bit telemetry stamp, unwrapped to the period nearest the
  // node time that corresponds to `host_now_us`.
  std::uint64_t unwrap_node_us(std::uint32_t stamp, double host_now_us) const;
  double last_delay_us() const { return last_delay_us_; }

 private:
  struct Sample {
    double host_us;
    double offset_us;
    double delay_us;
  };
  void fit() const;

  ClockSyncOptions options_;
  std::deque<Sample> samples_;
  double last_delay_us_ = 0;
  mutable bool fitted_ = false;
  mutable double ref_us_ = 0;
  mutable double intercept_ = 0;
  mutable double slope_ = 0;
};

// Counts the messages of one periodic stream by their u16 sequence numbers: gaps (messages
// that never arrived), duplicates and out-of-order arrivals.
class SequenceTracker {
 public:
  // Returns the number of messages lost just before this one (0 when in order).
  std::uint32_t observe(std::uint16_t seq);
  void reset() { started_ = false; }

  std::uint64_t received() const { return received_; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t stale() const { return stale_; }  // duplicates or late arrivals

 private:
  bool started_ = false;
  std::uint16_t expected_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t gaps_ = 0;
  std::uint64_t stale_ = 0;
};

}  // namespace vergence::link
