// Host time per camera frame of `vergence run` (issue #9): the work the pipeline does for one
// frame while the robot moves — predict with the odometry, score the visible features, weigh
// staying against a saccade to each of them over the horizon (§V-B, slam::choose_fixation),
// search the fixated feature's S ellipses in a rendered stereo pair (NSSD), and update —
// with N features in the map (BM_HostFrame/N). The real-time factor of the whole simulation is
// metrics.json's sim_time_s / wall_time_s. Measured, never asserted.
#include <benchmark/benchmark.h>

#include <random>

#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/lookahead.hpp"
#include "vergence/slam/motion_model.hpp"
#include "vergence/slam/selection.hpp"
#include "vergence/vision/measurement.hpp"
#include "vergence/vision/patch.hpp"
#include "vergence/world/renderer.hpp"

namespace {

namespace slam = vergence::slam;
namespace vision = vergence::vision;
namespace world = vergence::world;

const std::string kSource = VERGENCE_SOURCE_DIR;

struct Setup {
  world::Scene scene = world::load_scene(kSource + "/config/worlds/corridor.yaml");
  world::HeadRig rig = world::load_head_rig(kSource + "/config/robot/head-geometry.yaml");
  vision::HeadModel head = vision::load_head_model(kSource + "/config/robot/head-geometry.yaml");
  world::Renderer renderer{scene};
  vision::StereoFrame frame;
  cv::Mat patch;
  slam::IdealisedHeadModel model{[this] {
    slam::HeadOptions o;
    o.interocular_m = head.geometry.interocular_m;
    o.head_height_m = head.geometry.head_height_m;
    return o;
  }()};

  Setup() {
    // The fixated feature: the centre of the left image, looking at the left wall.
    const vergence::common::HeadAngles q{0.5, 0.0, 0.05, 0.05};
    const auto im = renderer.render_stereo(rig, {0.0, 0.0, 0.0}, {0.5, 0.0, 0.05, 0.05}, 0.0);
    frame.left = im.left;
    frame.right = im.right;
    frame.joints = q;
    frame.joints_latched = true;
    patch = vision::extract_patch(frame.left, {head.left.cx_px, head.left.cy_px}, 15);
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

void BM_HostFrame(benchmark::State& state) {
  Setup& s = setup();
  const auto n = static_cast<int>(state.range(0));
  // A map of n features spread over the walls ahead, as acquisition leaves it.
  slam::Filter filter{slam::PoseVector::Zero(), slam::Mat3::Zero()};
  std::mt19937_64 rng{1};
  std::uniform_real_distribution<double> pan{-1.2, 1.2}, elev{-0.2, 0.2}, dist{1.0, 4.0};
  slam::OdometryMotionModel odometry;
  for (int i = 0; i < n; ++i) {
    const double d = dist(rng);
    filter.add_feature(s.model, {pan(rng), elev(rng), std::atan(0.09 / d)});
    filter.predict(odometry.step(filter.pose(), {0.02, 0.0, 0.001}));
  }
  const slam::FeatureId fixated = filter.features().front().id;
  slam::BicycleMotionModel bicycle;
  slam::Lookahead work;
  std::vector<slam::FixationOption> options;
  std::vector<slam::MotionStep> steps;
  const vision::FrontEndOptions frontend;
  for (auto _ : state) {
    state.PauseTiming();
    slam::Filter f = filter;  // every frame starts from the same map
    state.ResumeTiming();
    f.predict(odometry.step(f.pose(), {0.03, 0.0, 0.001}));
    // §V-B: every visible feature is an option; saccades cost 2 measurements here.
    options.assign(1, {fixated, 0});
    for (const auto& r : f.features())
      if (r.id != fixated && f.visibility(r.id, s.model) == slam::kVisible)
        options.push_back({r.id, 2});
    steps.clear();
    slam::PoseVector pose = f.pose();
    for (int k = 0; k < 3; ++k) {
      steps.push_back(bicycle.step(pose, {0.3, 0.0, 0.1}));
      pose = steps.back().pose;
    }
    benchmark::DoNotOptimize(slam::choose_fixation(f, s.model, options, steps, work));
    // Search and update the fixated feature.
    const slam::InnovationPrediction p = f.predict_measurement(fixated, s.model);
    const vision::IdealAngles predicted{p.prediction.h[0], p.prediction.h[1], p.prediction.h[2]};
    const auto ellipses = vision::project_innovation(s.head, s.frame.joints, predicted, p.S);
    if (ellipses) {
      const auto m = vision::measure_feature(s.head, s.frame, s.patch, *ellipses, frontend);
      if (m.ok())
        benchmark::DoNotOptimize(f.update(fixated, s.model, m.measurement.angles.vector()));
    }
  }
  state.counters["options"] = static_cast<double>(options.size());
}
BENCHMARK(BM_HostFrame)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
