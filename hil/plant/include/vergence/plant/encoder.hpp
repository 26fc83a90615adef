// Incremental quadrature encoder: quantises a shaft angle into counts, latches the count at the
// index mark (as a timer's capture register does), and can add noise, glitches or die.
#pragma once

#include <cstdint>

#include "vergence/plant/params.hpp"
#include "vergence/plant/random.hpp"

namespace vergence::plant {

class Encoder {
 public:
  Encoder() = default;
  // `power_on_angle_rad` is the shaft angle at power-on; the counter reads 0 there.
  Encoder(const EncoderParams& params, double power_on_angle_rad, std::uint64_t seed);

  // Advance to a new true shaft angle after `dt_s` seconds (called once per plant substep, so
  // the index mark is never jumped over unnoticed).
  void update(double shaft_angle_rad, double dt_s);

  // Take the sample that the firmware reads this tick (noise is drawn here, once per tick).
  void sample(double shaft_angle_rad);

  // The counter as the firmware's timer holds it (wraps as int64; the HAL truncates it).
  std::int64_t count() const { return sampled_count_; }

  // Index capture: set when the mark passed since the flag was last cleared.
  bool index_latched() const { return index_latched_; }
  std::int64_t index_count() const { return index_count_; }
  void clear_index() { index_latched_ = false; }

  // The controller lost power: its counter restarts from 0 at the present shaft angle (a dead
  // encoder stays dead; that is a fault of the encoder, not of the controller).
  void power_cycle(double shaft_angle_rad);

  // Faults.
  void set_dead(bool dead) { dead_ = dead; }
  bool dead() const { return dead_; }
  void inject_glitch(std::int64_t counts) { glitch_offset_ += counts; }

  const EncoderParams& params() const { return params_; }

 private:
  std::int64_t quantise(double shaft_angle_rad) const;

  EncoderParams params_{};
  Rng rng_{};
  double counts_per_rad_ = 0.0;
  std::int64_t zero_count_ = 0;
  std::int64_t glitch_offset_ = 0;
  std::int64_t sampled_count_ = 0;
  std::int64_t index_rev_ = 0;  // which revolution (relative to the index mark) the shaft is in
  std::int64_t index_count_ = 0;
  bool index_latched_ = false;
  bool dead_ = false;
};

}  // namespace vergence::plant
