// Deterministic pseudo-random numbers for the plant's noise sources.
//
// The standard library's distributions are implementation-defined, so the same seed could give
// different noise with another standard library. The emulator promises a bit-identical
// ground-truth log for the same seed, so the plant uses its own generator (xoshiro256**, seeded
// through splitmix64) and its own normal deviate (Box–Muller), both fully specified here.
#pragma once

#include <cstdint>

namespace vergence::plant {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }

  void reseed(std::uint64_t seed);

  // Next raw 64-bit output (xoshiro256**).
  std::uint64_t next_u64();

  // Uniform in [0, 1) with 53 random bits.
  double uniform();

  // Standard normal deviate (Box–Muller; the second value of each pair is kept for the next call).
  double normal();

  // True with probability p (clamped to [0, 1]).
  bool bernoulli(double p);

  // A seed for an independent stream derived from this generator's seed and a stream number,
  // so that each axis or noise source has its own stream and adding one does not shift others.
  static std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

 private:
  std::uint64_t s_[4]{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace vergence::plant
