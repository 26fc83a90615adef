#include "vergence/plant/encoder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vergence::plant {

Encoder::Encoder(const EncoderParams& params, double power_on_angle_rad, std::uint64_t seed)
    : params_(params),
      rng_(seed),
      counts_per_rad_(static_cast<double>(params.counts_per_rev) / (2.0 * std::numbers::pi)) {
  zero_count_ = 0;
  zero_count_ = quantise(power_on_angle_rad);
  index_rev_ = static_cast<std::int64_t>(
      std::floor((power_on_angle_rad - params_.index_angle_rad) / (2.0 * std::numbers::pi)));
  sampled_count_ = 0;
}

void Encoder::power_cycle(double shaft_angle_rad) {
  zero_count_ = 0;
  zero_count_ = quantise(shaft_angle_rad);
  glitch_offset_ = 0;
  index_latched_ = false;
  sampled_count_ = 0;
}

std::int64_t Encoder::quantise(double shaft_angle_rad) const {
  return static_cast<std::int64_t>(std::floor(shaft_angle_rad * counts_per_rad_)) - zero_count_;
}

void Encoder::update(double shaft_angle_rad, double dt_s) {
  const auto rev = static_cast<std::int64_t>(
      std::floor((shaft_angle_rad - params_.index_angle_rad) / (2.0 * std::numbers::pi)));
  if (rev != index_rev_) {
    // The mark lies at the boundary between the two revolutions; latch the count it reads
    // there, in integers so that the latched value is exact.
    const std::int64_t boundary = std::max(rev, index_rev_);
    index_rev_ = rev;
    if (!dead_) {
      const auto mark_counts =
          static_cast<std::int64_t>(std::floor(params_.index_angle_rad * counts_per_rad_));
      index_count_ = boundary * params_.counts_per_rev + mark_counts - zero_count_ + glitch_offset_;
      index_latched_ = true;
    }
  }
  if (params_.glitch_rate_hz > 0.0 && !dead_ && rng_.bernoulli(params_.glitch_rate_hz * dt_s)) {
    glitch_offset_ += rng_.bernoulli(0.5) ? params_.glitch_counts : -params_.glitch_counts;
  }
}

void Encoder::sample(double shaft_angle_rad) {
  if (dead_) return;  // a dead encoder's counter no longer moves
  double sensed = shaft_angle_rad;
  if (params_.noise_rad > 0.0) sensed += params_.noise_rad * rng_.normal();
  sampled_count_ = quantise(sensed) + glitch_offset_;
}

}  // namespace vergence::plant
