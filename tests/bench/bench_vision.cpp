// Benchmarks of the vision front end and the renderer (issue #8). Goals on this machine:
// BM_RenderStereoPair >= 50 pairs/s at 640x480, BM_MeasureFeature <= 1 ms,
// BM_AcquireFeatures <= 5 ms. Measured, never asserted.
#include "vergence/vision/measurement.hpp"
#include "vergence/world/renderer.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>

namespace {

namespace vision = vergence::vision;
namespace world = vergence::world;

const std::string kSource = VERGENCE_SOURCE_DIR;

struct Corridor {
  world::Scene scene = world::load_scene(kSource + "/config/worlds/corridor.yaml");
  world::HeadRig rig = world::load_head_rig(kSource + "/config/robot/head-geometry.yaml");
  vision::HeadModel head = vision::load_head_model(kSource + "/config/robot/head-geometry.yaml");
  world::Renderer renderer{scene};
  // Looking at the left wall a little ahead, fixating at 1.8 m.
  world::GroundPose robot{0.0, 1.0, 0.0};
  vergence::common::HeadAngles joints{0.5, 0.0, 0.05, 0.05};

  vision::StereoFrame expose(const vergence::common::HeadAngles& q) {
    const auto im = renderer.render_stereo(
        rig, robot, {q.pan_rad, q.elevation_rad, q.vergence_left_rad, q.vergence_right_rad}, 0.0);
    vision::StereoFrame f;
    f.left = im.left;
    f.right = im.right;
    f.joints = q;
    f.joints_latched = true;
    return f;
  }
};

Corridor& corridor() {
  static Corridor c;
  return c;
}

void BM_RenderStereoPair(benchmark::State& state) {
  Corridor& c = corridor();
  const world::RigJoints q{0.1, 0.0, 0.03, 0.03};
  for (auto _ : state) {
    auto im = c.renderer.render_stereo(c.rig, c.robot, q, 0.0);
    benchmark::DoNotOptimize(im.left.data);
  }
  state.SetItemsProcessed(state.iterations());  // pairs
}
BENCHMARK(BM_RenderStereoPair)->Unit(benchmark::kMillisecond);

void BM_AcquireFeatures(benchmark::State& state) {
  Corridor& c = corridor();
  const vision::StereoFrame f = c.expose(c.joints);
  const cv::Rect region = vision::central_region(f.left.size());
  for (auto _ : state) {
    const auto cand = vision::find_stereo_candidate(c.head, f, region);
    if (cand.failure != vision::AcquireFailure::none) {
      state.SkipWithError("no stereo candidate in the corridor frame");
      break;
    }
    benchmark::DoNotOptimize(cand.point_robot);
  }
}
BENCHMARK(BM_AcquireFeatures)->Unit(benchmark::kMillisecond);

void BM_MeasureFeature(benchmark::State& state) {
  Corridor& c = corridor();
  const vision::StereoFrame f = c.expose(c.joints);
  const auto acquired =
      vision::acquire_feature(c.head, f, vision::central_region(f.left.size()),
                              [&](const vergence::common::HeadAngles& q) { return c.expose(q); });
  if (!acquired.ok()) {
    state.SkipWithError("acquisition failed in the corridor frame");
    return;
  }
  const vision::StereoFrame g = c.expose(acquired.feature.fixation);
  // A typical S: 3-sigma ellipses of about 20 px half-width at f = 500 px.
  const Eigen::Matrix3d S = Eigen::Vector3d(1.8e-4, 1.8e-4, 2e-6).asDiagonal();
  const auto ellipses =
      vision::project_innovation(c.head, g.joints, acquired.feature.measurement.angles, S);
  if (!ellipses) {
    state.SkipWithError("the feature does not project");
    return;
  }
  state.counters["half_width_px"] = 3.0 * std::sqrt(ellipses->left.covariance_px2(0, 0));
  for (auto _ : state) {
    const auto m = vision::measure_feature(c.head, g, acquired.feature.patch, *ellipses);
    if (!m.ok()) {
      state.SkipWithError(vision::to_string(m.failure));
      break;
    }
    benchmark::DoNotOptimize(m.measurement.angles.pan_rad);
  }
}
BENCHMARK(BM_MeasureFeature)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
