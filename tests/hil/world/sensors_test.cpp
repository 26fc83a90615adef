#include "vergence/world/gps.hpp"
#include "vergence/world/laser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace vergence::world {
namespace {

const std::string kCorridor = std::string(VERGENCE_SOURCE_DIR) + "/config/worlds/corridor.yaml";

double beam(const SimScan& s, double angle_rad) {
  const auto i =
      static_cast<std::size_t>(std::lround((angle_rad - s.angle_min_rad) / s.angle_increment_rad));
  return static_cast<double>(s.ranges_m.at(i));
}

TEST(Laser, RangesToTheCorridorWalls) {
  const Scene s = load_scene(kCorridor);
  LaserOptions o;
  o.range_sigma_m = 0.0;
  o.max_range_m = 30.0;
  LaserScanner l(s, o);
  EXPECT_EQ(l.beams(), 361);
  const SimScan scan = l.scan({0.0, 0.0, 0.0}, 1.0);
  ASSERT_EQ(scan.ranges_m.size(), 361u);
  // Left (+x) wall at x = 1, right at x = -1, end wall at z = 18 (mount 0.2 m ahead).
  EXPECT_NEAR(beam(scan, M_PI / 2), 1.0, 1e-5);
  EXPECT_NEAR(beam(scan, -M_PI / 2), 1.0, 1e-5);
  EXPECT_NEAR(beam(scan, 0.0), 17.8, 1e-4);
  // Beam 216 (18 degrees left) meets the left wall at 1 / sin(18 deg).
  const double a = scan.angle_min_rad + 216 * scan.angle_increment_rad;
  EXPECT_NEAR(static_cast<double>(scan.ranges_m[216]), 1.0 / std::sin(a), 1e-4);
  // Turned left by 90 degrees: straight ahead is the left wall.
  const SimScan turned = l.scan({0.0, 0.0, M_PI / 2}, 1.0);
  EXPECT_NEAR(beam(turned, 0.0), 1.0 - 0.2, 1e-5);
}

TEST(Laser, NoReturnIsMaxRangeAndNoiseHasItsSd) {
  const Scene open = parse_scene(
      "textures:\n  n: {type: uniform}\nplanes:\n"
      "  - {texture: n, origin: [-50, 0, 5], u: [100, 0, 0], v: [0, 2, 0]}\n",
      "open.yaml");
  LaserOptions o;
  o.angle_min_rad = -M_PI;
  o.angle_max_rad = M_PI - 0.01;
  o.range_sigma_m = 0.02;
  o.mount_forward_m = 0.0;
  LaserScanner l(open, o);
  const SimScan scan = l.scan({0.0, 0.0, 0.0}, 0.0);
  EXPECT_DOUBLE_EQ(beam(scan, M_PI - 0.02), o.max_range_m);
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const double e = beam(l.scan({0.0, 0.0, 0.0}, 0.0), 0.0) - 5.0;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.006);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.004);
}

// The ground truth of what a laser sees of each mover: the beams that return from it first.
// One mover in front, one hidden behind it, one behind the scanner (outside its 180°).
TEST(Laser, CountsTheBeamsThatReturnFromEachMover) {
  const Scene s = parse_scene(
      "textures:\n  n: {type: uniform}\nmovers:\n"
      "  - {name: front, size: [1, 1.5, 1], texture: n, trajectory: [{t_s: 0, x_m: 0, z_m: 5}]}\n"
      "  - {name: hidden, size: [0.5, 1.5, 0.5], texture: n, trajectory: "
      "[{t_s: 0, x_m: 0, z_m: 9}]}\n"
      "  - {name: behind, size: [1, 1.5, 1], texture: n, trajectory: [{t_s: 0, x_m: 0, "
      "z_m: -5}]}\n",
      "movers.yaml");
  LaserOptions o;
  o.mount_forward_m = 0.0;
  const LaserScanner l(s, o);
  const std::vector<int> n = l.returns_per_mover({0, 0, 0}, 0.0);
  ASSERT_EQ(n.size(), 3U);
  // 1 m wide at 4.5 m: 2 atan(0.5 / 4.5) = 12.7°, 25 or 26 beams at 0.5°.
  EXPECT_GE(n[0], 25);
  EXPECT_LE(n[0], 26);
  EXPECT_EQ(n[1], 0);
  EXPECT_EQ(n[2], 0);
  // Turned round, the scanner sees the one that was behind it, and only that one.
  const std::vector<int> turned = l.returns_per_mover({0, 0, M_PI}, 0.0);
  EXPECT_EQ(turned[0], 0);
  EXPECT_GE(turned[2], 25);
}

TEST(Laser, SeesMovingObjects) {
  const Scene s = parse_scene(
      "textures:\n  n: {type: uniform}\nmovers:\n  - {size: [1, 1.5, 1], texture: n, trajectory:"
      " [{t_s: 0, x_m: 10, z_m: 5}, {t_s: 10, x_m: -10, z_m: 5}]}\n",
      "movers.yaml");
  LaserOptions o;
  o.range_sigma_m = 0.0;
  o.mount_forward_m = 0.0;
  LaserScanner l(s, o);
  EXPECT_NEAR(beam(l.scan({0, 0, 0}, 5.0), 0.0), 4.5, 1e-6);  // its near face at z = 4.5
  EXPECT_DOUBLE_EQ(beam(l.scan({0, 0, 0}, 0.0), 0.0), o.max_range_m);
}

TEST(Gps, BiasAndNoiseHaveTheirStatistics) {
  GpsOptions o;
  o.noise_sigma_m = 0.5;
  o.bias_sigma_m = 1.0;
  o.bias_time_constant_s = 5.0;
  GpsReceiver g(o);
  double se = 0.0;
  double sb = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double t = 0.2 * i;
    const SimGpsFix f = g.fix(t, 3.0, 4.0);
    const double white = f.x_m - 3.0 - g.bias_x_m();
    se += white * white;
    sb += g.bias_x_m() * g.bias_x_m();
    EXPECT_DOUBLE_EQ(f.time_s, t);
  }
  EXPECT_NEAR(std::sqrt(se / n), 0.5, 0.02);
  EXPECT_NEAR(std::sqrt(sb / n), 1.0, 0.15);  // 800 correlation times
  EXPECT_NEAR(g.fix(4000.0, 0, 0).sigma_m, std::hypot(0.5, 1.0), 1e-12);
}

TEST(Gps, TheBiasIsCorrelatedOverItsTimeConstant) {
  GpsOptions o;
  o.bias_time_constant_s = 100.0;
  GpsReceiver g(o);
  g.fix(0.0, 0, 0);
  const double b0 = g.bias_x_m();
  g.fix(0.1, 0, 0);
  EXPECT_NEAR(g.bias_x_m(), b0, 0.1);  // SD of the change: sqrt(1 - e^-0.002) = 0.045
}

TEST(Gps, AConstantOffsetShiftsEveryFixAsThePaperDegradesItsGps) {
  // Li & Nashashibi: bias (8 m, 6 m), noise sigma 7 m. The mean error over many fixes is the
  // offset; the scatter about it is the noise.
  GpsOptions o;
  o.bias_offset_x_m = 8.0;
  o.bias_offset_z_m = 6.0;
  o.bias_sigma_m = 0.0;
  o.noise_sigma_m = 7.0;
  GpsReceiver g(o);
  double mx = 0.0;
  double mz = 0.0;
  double sx = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const SimGpsFix f = g.fix(0.2 * i, 10.0, -5.0);
    mx += f.x_m - 10.0;
    mz += f.z_m + 5.0;
    sx += (f.x_m - 18.0) * (f.x_m - 18.0);
  }
  EXPECT_NEAR(mx / n, 8.0, 0.2);
  EXPECT_NEAR(mz / n, 6.0, 0.2);
  EXPECT_NEAR(std::sqrt(sx / n), 7.0, 0.15);
  EXPECT_DOUBLE_EQ(g.bias_x_m(), 8.0);
  EXPECT_DOUBLE_EQ(g.bias_z_m(), 6.0);
}

}  // namespace
}  // namespace vergence::world
