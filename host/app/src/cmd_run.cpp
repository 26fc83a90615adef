// `vergence run`: the whole active-vision robot on a scenario (config/scenarios/), in
// simulation: vergence-hil's firmware core and plant in lockstep with the host pipeline,
// talking headlink through the stream framing, the world renderer as the cameras. Writes
// metrics.json, the TUM trajectories, map.yaml and report.html into --out.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "vergence/app/command.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/app/run/report.hpp"
#include "vergence/app/run/scenario.hpp"
#include "vergence/app/run/sim_robot.hpp"
#include "vergence/nav/navigator.hpp"
#include "vergence/vision/error.hpp"
#include "vergence/vision/head.hpp"

namespace {

using vergence::app::CommandError;

struct RunArgs {
  std::string scenario;
  std::uint64_t seed = 1;
  std::string out;
  std::string config_dir = VERGENCE_CONFIG_DIR;
  bool realtime = false;
  bool quiet = false;
};

void run(const RunArgs& a) {
  namespace app = vergence::app;
  app::Scenario sc;
  vergence::nav::Plan plan;
  vergence::vision::HeadModel head;
  try {
    sc = app::load_scenario(app::resolve_scenario(a.scenario, a.config_dir));
    plan = vergence::nav::load_plan(sc.plan);
    head = vergence::vision::load_head_model(sc.head_geometry.string());
  } catch (const std::exception& e) {
    throw CommandError{e.what(), 2};
  }
  const std::string out = a.out.empty() ? "run-" + sc.name : a.out;
  std::fprintf(stderr, "run: scenario %s (seed %llu): %s\n", sc.name.c_str(),
               static_cast<unsigned long long>(a.seed), sc.description.c_str());

  app::SimRobotOptions so;
  so.robot_file = sc.robot;
  so.head_geometry_file = sc.head_geometry;
  so.world_file = sc.world;
  so.seed = a.seed;
  so.realtime = a.realtime;
  app::SimRobot robot{so};
  if (sc.set_head_limits)
    robot.set_head_limits(sc.head_max_velocity_rad_s, sc.head_max_accel_rad_s2);
  std::fprintf(stderr, "run: %s\n", robot.describe().c_str());

  app::PipelineInputs in;
  in.scenario = sc;
  in.plan = plan;
  in.head = head;
  in.landmarks = robot.scene().landmarks;
  in.seed = a.seed;
  const bool tty = isatty(STDERR_FILENO) != 0;
  double next_line = 0.0;
  if (!a.quiet) {
    in.progress = [tty, &next_line](const app::Progress& p) {
      const double rtf = p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0;
      if (!tty && p.sim_time_s < next_line) return;
      next_line = p.sim_time_s + 10.0;
      std::fprintf(stderr,
                   "%srun: t = %6.1f s sim  %5.1fx real time  %2zu features  fixating %-10s"
                   "  waypoint %zu lap %d%s",
                   tty ? "\r" : "", p.sim_time_s, rtf, p.features, p.fixation.c_str(), p.waypoint,
                   p.lap + 1, tty ? "" : "\n");
      std::fflush(stderr);
    };
  }
  app::RunRecord record = app::run_pipeline(robot, in);
  // The plan view of the scene for the report: every vertical surface (walls, doors, box sides)
  // as its footprint on the ground.
  for (const auto& q : robot.scene().quads) {
    if (std::abs(q.u.y()) > 1e-6 || std::abs(q.v.x()) + std::abs(q.v.z()) > 1e-6) continue;
    record.scene_outline.push_back(
        {q.origin.x(), q.origin.z(), q.origin.x() + q.u.x(), q.origin.z() + q.u.z()});
  }
  if (tty && !a.quiet) std::fprintf(stderr, "\n");
  app::write_run_outputs(record, out);
  const app::Metrics m = app::compute_metrics(record);
  std::printf(
      "run: %s done: %.1f s simulated in %.1f s (%.1fx real time); final error %.3f m, %.2f deg; "
      "mean robot NEES %.2f (95%% bound %.2f); %llu features, %llu measurements, %llu fixation "
      "switches\n",
      sc.name.c_str(), m.sim_time_s, m.wall_time_s, m.real_time_factor, m.final_position_error_m,
      m.final_heading_error_rad * 180.0 / 3.141592653589793, m.mean_robot_nees,
      m.robot_nees_bound_95, static_cast<unsigned long long>(m.features_initialised),
      static_cast<unsigned long long>(m.measurements),
      static_cast<unsigned long long>(m.fixation_switches));
  std::printf("run: outputs in %s (report: %s/report.html)\n", out.c_str(), out.c_str());
}

const vergence::app::CommandRegistration reg{
    "run", [](CLI::App& top) {
      auto args = std::make_shared<RunArgs>();
      auto* c = top.add_subcommand(
          "run",
          "Run the active-vision robot on a scenario in simulation (firmware core + plant + "
          "rendered cameras, headlink between them) and write metrics.json, trajectory_est.tum, "
          "trajectory_gt.tum, map.yaml and report.html");
      c->add_option("--scenario", args->scenario,
                    "scenario name (config/scenarios/NAME.yaml) or path to a scenario file")
          ->required();
      c->add_option("--seed", args->seed, "seed of every noise source (default 1)");
      c->add_option("--out", args->out, "output directory (default ./run-NAME)");
      c->add_option("--config", args->config_dir, "configuration directory")->capture_default_str();
      c->add_flag("--realtime", args->realtime, "pace the simulation to the wall clock");
      c->add_flag("--quiet", args->quiet, "no progress line");
      c->callback([args] { run(*args); });
    }};

}  // namespace
