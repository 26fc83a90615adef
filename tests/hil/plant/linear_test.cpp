#include "vergence/plant/linear.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vergence::plant {
namespace {

// A first-order lag x' = −x/τ + u/τ: exact step response x(t) = 1 − e^{−t/τ}.
TEST(DiscreteModel, FirstOrderLagMatchesExponential) {
  ContinuousModel m;
  const double tau = 0.003;
  m.a[1][1] = -1.0 / tau;
  m.b[1][0] = 1.0 / tau;
  m.a[0][1] = 1.0;  // state 0 integrates state 1
  const double dt = 1e-4;
  const DiscreteModel d(m, dt);
  StateVector x{};
  for (int k = 1; k <= 200; ++k) {
    x = d.step(x, {1.0, 0.0});
    const double t = k * dt;
    EXPECT_NEAR(x[1], 1.0 - std::exp(-t / tau), 1e-13);
    EXPECT_NEAR(x[0], t - tau * (1.0 - std::exp(-t / tau)), 1e-13);
  }
}

// An undamped oscillator over a long step (large ‖A dt‖ exercises the scaling and squaring).
TEST(DiscreteModel, OscillatorOverLargeStep) {
  ContinuousModel m;
  const double w = 50.0;
  m.a[0][1] = 1.0;
  m.a[1][0] = -w * w;
  const double dt = 0.37;
  const DiscreteModel d(m, dt);
  const StateVector x = d.step({1.0, 0.0, 0.0}, {0.0, 0.0});
  EXPECT_NEAR(x[0], std::cos(w * dt), 1e-10);
  EXPECT_NEAR(x[1], -w * std::sin(w * dt), 1e-8);
}

}  // namespace
}  // namespace vergence::plant
