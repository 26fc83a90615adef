// `vergence run` on a robot: the real-robot RobotPort (ClientRobot: a headlink Client, here on
// the pty of a `vergence-hil --pty --realtime` child process, and a camera source of PNG
// files) under the real pipeline, and the CLI's robot path failing cleanly on a missing link.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hil_process.hpp"
#include "shell.hpp"
#include "vergence/active/landmark_file.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/emulator/core_firmware.hpp"
#include "vergence/fw/params.hpp"
#include "vergence/link/client.hpp"
#include "vergence/nav/plan.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/report/report.hpp"
#include "vergence/robot/client_robot.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/transport/serial.hpp"
#include "vergence/vision/video_source.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace vergence;

const std::string kConfig = VERGENCE_CONFIG_DIR;

using vergence::test::fresh_dir;

#ifdef VERGENCE_HIL_EXE

// `vergence-hil --pty --realtime` on the default robot.
class HilProcess : public vergence::test::HilProcess {
 public:
  explicit HilProcess(double duration_s)
      : vergence::test::HilProcess(VERGENCE_HIL_EXE, kConfig + "/robot/default.yaml", duration_s) {}
};

// Stereo PNGs for a camera that always sees one X-junction target at the principal point of
// both images, on a faint smooth background. Frames are the same whatever the head does, so
// the only target that stays where the head's model predicts it is one the head fixates: the
// acquisition converges on it at once and every measurement agrees with the head's angles.
void write_frames(const fs::path& dir, const vision::HeadModel& head, int count) {
  std::mt19937 rng{7};
  for (int k = 0; k < count; ++k) {
    for (const bool left : {true, false}) {
      const vision::CameraModel& cam = left ? head.left : head.right;
      cv::Mat noise(cam.height_px, cam.width_px, CV_32F);
      cv::randn(noise, 0.0, 6.0);
      cv::GaussianBlur(noise, noise, cv::Size{0, 0}, 6.0);
      cv::Mat image(cam.height_px, cam.width_px, CV_8U);
      for (int v = 0; v < image.rows; ++v) {
        for (int u = 0; u < image.cols; ++u) {
          const double du = u - cam.cx_px;
          const double dv = v - cam.cy_px;
          const double window = std::exp(-(du * du + dv * dv) / (2.0 * 9.0 * 9.0));
          const double checker = du * dv > 0 ? 1.0 : -1.0;
          const double grey = 128.0 + static_cast<double>(noise.at<float>(v, u)) +
                              90.0 * checker * window + std::normal_distribution<>{0.0, 1.0}(rng);
          image.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(grey);
        }
      }
      char name[32];
      std::snprintf(name, sizeof name, "%s_%04d.png", left ? "left" : "right", k);
      ASSERT_TRUE(cv::imwrite((dir / name).string(), image));
    }
  }
}

// The PNG sequence through VideoCapture (what `vergence run --left/--right` uses), from the
// start again at its end: a camera that does not run out during the test.
class LoopingFiles final : public vision::CameraSource {
 public:
  LoopingFiles(std::string left, std::string right)
      : left_(std::move(left)), right_(std::move(right)) {
    open();
  }
  std::optional<vision::StereoFrame> next() override {
    auto f = source_->next();
    if (!f) {
      open();
      f = source_->next();
    }
    return f;
  }
  std::string describe() const override { return "looping " + source_->describe(); }

 private:
  void open() { source_ = std::make_unique<vision::VideoCaptureSource>(left_, right_); }
  std::string left_, right_;
  std::unique_ptr<vision::VideoCaptureSource> source_;
};

double firmware_default(const fw::ControllerConfig& config, const char* axis, const char* name) {
  for (std::size_t k = 0; k < fw::ParamTable::count(); ++k) {
    const auto info = fw::ParamTable::find(fw::ParamTable::id_at(k));
    if (info && info->axis && std::string{info->axis} == axis && std::string{info->name} == name)
      return static_cast<double>(
          static_cast<float>(fw::ParamTable::get(config, info->id)->as_double()));
  }
  ADD_FAILURE() << "no parameter " << axis << "." << name;
  return 0.0;
}

TEST(RobotPath, PipelineDrivesVergenceHilOverAPty) {
  const auto wall_start = std::chrono::steady_clock::now();
  const fs::path dir = fresh_dir("robot_path");
  std::ofstream{dir / "plan.yaml"} << "name: ahead\nmode: continuous\nspeed_mps: 0.3\n"
                                      "arrive_tolerance_m: 0.05\nlaps: 1\n"
                                      "waypoints: [[0.0, 0.3]]\n";
  std::ofstream{dir / "scenario.yaml"}
      << "name: robot-path\ndescription: ClientRobot against vergence-hil\n"
      << "world: " << kConfig << "/worlds/corridor.yaml\n"
      << "robot: " << kConfig << "/robot/default.yaml\n"
      << "head_geometry: " << kConfig << "/robot/head-geometry.yaml\n"
      << "plan: plan.yaml\nmax_sim_time_s: 8\nframe_rate_hz: 10\nfixation: switching\n"
      << "min_visible_features: 1\n";

  app::PipelineInputs in;
  in.scenario = scenario::load_scenario(dir / "scenario.yaml");
  in.plan = nav::load_plan(in.scenario.plan);
  in.head = vision::load_head_model(in.scenario.head_geometry.string());
  in.landmarks = active::load_landmarks(in.scenario.world);
  write_frames(dir, in.head, 3);

  HilProcess hil{40.0};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  auto serial = transport::SerialTransport::open(hil.pty());
  auto channel = transport::make_stream_channel(*serial);
  link::Client client{*channel};
  client.connect();
  // A loaded CI machine can stall either process for longer than the node's 100 ms heartbeat
  // watchdog (the latched heartbeat fault then refuses the drive): this test is about the path,
  // not about real-time scheduling, so the watchdog gets a second.
  for (std::size_t k = 0; k < fw::ParamTable::count(); ++k) {
    const auto info = fw::ParamTable::find(fw::ParamTable::id_at(k));
    if (info && !info->axis && std::string{info->name} == "heartbeat_timeout_s")
      client.param_set(info->id, headlink::ParamType::float32, std::bit_cast<std::uint32_t>(1.0f));
    // A base of another size: the host takes the wheelbase from the controller, not a constant.
    if (info && !info->axis && std::string{info->name} == "wheelbase_m")
      client.param_set(info->id, headlink::ParamType::float32, std::bit_cast<std::uint32_t>(0.62f));
  }
  LoopingFiles cameras{(dir / "left_%04d.png").string(), (dir / "right_%04d.png").string()};

  vergence::report::RunRecord record;
  robot::HeadLimits limits;
  common::GroundPose odometry;
  robot::ClientRobotStats stats;
  {
    robot::ClientRobot robot{client, cameras};
    EXPECT_LT(robot.now_s(), 0.1);
    limits = robot.head_limits();
    EXPECT_EQ(robot.wheelbase_m(), static_cast<double>(0.62f)) << "the node's parameter";
    record = app::run_pipeline(robot, in);  // returns: the run ends by itself
    std::this_thread::sleep_for(100ms);     // the last Odometry after the stop
    odometry = robot.odometry();
    stats = robot.stats();
  }
  client.disconnect();

  std::printf(
      "robot path: %.2f s, %zu steps, %llu features, %llu measurements (%llu failed), %llu "
      "saccades (%llu refused), %llu frames; odometry x %.3f z %.3f m heading %.3f rad\n",
      record.sim_time_s, record.steps.size(),
      static_cast<unsigned long long>(record.features_initialised),
      static_cast<unsigned long long>(record.measurements),
      static_cast<unsigned long long>(record.failed_measurements),
      static_cast<unsigned long long>(stats.saccades_planned),
      static_cast<unsigned long long>(stats.saccades_refused),
      static_cast<unsigned long long>(stats.frames), odometry.x_m, odometry.z_m, odometry.phi_rad);

  // The planner limits are the firmware's defaults for this robot.
  const fw::ControllerConfig defaults =
      emulator::controller_config_for(plant::load_robot_config(kConfig + "/robot/default.yaml"));
  EXPECT_DOUBLE_EQ(limits.pan.max_velocity_rad_s,
                   firmware_default(defaults, "pan", "max_velocity_rad_s"));
  EXPECT_DOUBLE_EQ(limits.pan.max_accel_rad_s2,
                   firmware_default(defaults, "pan", "max_accel_rad_s2"));
  EXPECT_DOUBLE_EQ(limits.elevation.max_velocity_rad_s,
                   firmware_default(defaults, "elevation", "max_velocity_rad_s"));
  EXPECT_DOUBLE_EQ(limits.elevation.max_accel_rad_s2,
                   firmware_default(defaults, "elevation", "max_accel_rad_s2"));
  EXPECT_DOUBLE_EQ(limits.vergence.max_velocity_rad_s,
                   firmware_default(defaults, "vergence_left", "max_velocity_rad_s"));
  EXPECT_DOUBLE_EQ(limits.vergence.max_accel_rad_s2,
                   firmware_default(defaults, "vergence_left", "max_accel_rad_s2"));

  // The head moved on the pipeline's saccades, the frames were taken, the base drove forward.
  EXPECT_GE(stats.saccades_planned, 1U);
  EXPECT_GT(stats.frames, 0U);
  EXPECT_GT(stats.axis_states, 100U);
  EXPECT_GE(record.features_initialised, 1U);
  EXPECT_GT(odometry.z_m, 0.1) << "x " << odometry.x_m << " heading " << odometry.phi_rad;
  EXPECT_LT(std::abs(odometry.x_m), 0.1);
  EXPECT_LE(record.sim_time_s, 8.0 + 1.0);
  ASSERT_FALSE(record.steps.empty());

  // The outputs, without ground truth.
  const fs::path out = dir / "out";
  vergence::report::write_run_outputs(record, out);
  for (const char* f :
       {"metrics.json", "trajectory_est.tum", "trajectory_gt.tum", "map.yaml", "report.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream metrics_file{out / "metrics.json"};
  const auto metrics = nlohmann::json::parse(metrics_file);
  EXPECT_TRUE(metrics["final_position_error_m"].is_null()) << metrics.dump();
  EXPECT_TRUE(metrics["mean_robot_nees"].is_null()) << metrics.dump();
  EXPECT_GT(metrics["sim_time_s"].get<double>(), 1.0);
  EXPECT_GE(metrics["features_initialised"].get<int>(), 1);
  std::ifstream gt{out / "trajectory_gt.tum"};
  std::string line;
  int gt_lines = 0;
  while (std::getline(gt, line))
    if (!line.empty() && line[0] != '#') ++gt_lines;
  EXPECT_EQ(gt_lines, 0);

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  EXPECT_LT(wall_s, 40.0);
  if (!HasFailure()) fs::remove_all(dir);
}

#endif  // VERGENCE_HIL_EXE

#ifdef VERGENCE_EXE
TEST(RobotPath, CliFailsOnAMissingSerialDevice) {
  const fs::path dir = fresh_dir("robot_path_cli");
  const std::string command = std::string{VERGENCE_EXE} +
                              " run --serial /nonexistent --scenario corridor-round-trip --out " +
                              (dir / "out").string() + " 2>&1";
  FILE* p = popen(command.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string text;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), p) != nullptr)
    text += buffer.data();
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_NE(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("/nonexistent"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "out"));  // nothing written for a run that never started
  fs::remove_all(dir);
}

// Run `vergence` with `args`, its stdout and stderr together; returns the exit status (-1 when
// it did not exit).
int run_vergence(const std::string& args, std::string& text) {
  const std::string command = std::string{VERGENCE_EXE} + " " + args + " 2>&1";
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), p) != nullptr)
    text += buffer.data();
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

#ifdef VERGENCE_HIL_EXE
// A camera that cannot be opened, with the head controller there: the error names the device,
// and a run that never started writes nothing.
TEST(RobotPath, CliNamesACameraThatCannotBeOpened) {
  const fs::path dir = fresh_dir("robot_path_camera");
  HilProcess hil{20.0};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  std::string text;
  const int status = run_vergence("run --serial " + hil.pty() +
                                      " --left /nonexistent/video9 --right /nonexistent/video8 "
                                      "--scenario corridor-round-trip --duration 2 --out " +
                                      (dir / "out").string(),
                                  text);
  EXPECT_NE(status, 0) << text;
  EXPECT_NE(text.find("camera '/nonexistent/video9': cannot open"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}
#endif

// `vergence run --duration S` ends the run after S seconds whatever the scenario says: here a
// 240 s round trip, in simulation, cut to 3 s. The step in progress finishes first (an
// acquisition of features takes up to a second or so), then the run waits 0.5 s after its stop.
TEST(RunCli, DurationBoundsTheRun) {
  const fs::path dir = fresh_dir("run_duration");
  std::string text;
  ASSERT_EQ(run_vergence("run --quiet --scenario corridor-round-trip --duration 3 --out " +
                             (dir / "out").string(),
                         text),
            0)
      << text;
  std::ifstream in{dir / "out" / "metrics.json"};
  ASSERT_TRUE(in);
  const auto m = nlohmann::json::parse(in);
  EXPECT_GE(m["sim_time_s"].get<double>(), 3.0);
  EXPECT_LE(m["sim_time_s"].get<double>(), 3.0 + 0.5 + 1.5);
  text.clear();
  EXPECT_NE(run_vergence("run --scenario corridor-round-trip --duration 0", text), 0) << text;
  text.clear();
  EXPECT_EQ(run_vergence("run --scenario two-vehicles-campus --duration 5", text), 2) << text;
  EXPECT_NE(text.find("--duration does not apply"), std::string::npos) << text;
  fs::remove_all(dir);
}

// `vergence run --realtime` paces the simulation to the wall clock: it is never faster than
// real time (and a run in simulated time is free to be).
TEST(RunCli, RealtimeFlagPacesTheSimulationToTheWallClock) {
  const fs::path dir = fresh_dir("run_realtime");
  {
    std::ofstream plan{dir / "plan.yaml"};
    plan << "name: tiny\nspeed_mps: 0.2\nwaypoints: [[0.0, 0.3]]\n";
    std::ofstream sc{dir / "tiny.yaml"};
    sc << "name: tiny\nworld: " << kConfig << "/worlds/corridor.yaml\nrobot: " << kConfig
       << "/robot/default.yaml\nhead_geometry: " << kConfig
       << "/robot/head-geometry.yaml\nplan: plan.yaml\nmax_sim_time_s: 6\n"
          "min_visible_features: 1\n";
  }
  const std::string command = std::string{VERGENCE_EXE} + " run --realtime --quiet --scenario " +
                              (dir / "tiny.yaml").string() + " --out " + (dir / "out").string() +
                              " > " + (dir / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in{dir / "out" / "metrics.json"};
  ASSERT_TRUE(in);
  const auto m = nlohmann::json::parse(in);
  EXPECT_GT(m["sim_time_s"].get<double>(), 1.0);
  EXPECT_LE(m["real_time_factor"].get<double>(), 1.05);
  fs::remove_all(dir);
}
#endif

}  // namespace
