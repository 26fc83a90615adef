// How `vergence run` and `vergence head monitor` end when they cannot go on: the head controller
// lost under a run on the robot path (`vergence-hil --pty` killed), a run after a run (the
// watchdog fault the first session left), an --out that cannot be written, SIGTERM of a run.
// Each runs the real `vergence` binary; the robot cases against the firmware core in
// `vergence-hil`.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "hil_process.hpp"
#include "shell.hpp"
#include "vergence/fw/params.hpp"
#include "vergence/link/client.hpp"
#include "vergence/transport/serial.hpp"
#include "vergence/vision/head.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace vergence;
using vergence::test::fresh_dir;

const std::string kConfig = VERGENCE_CONFIG_DIR;

#ifdef VERGENCE_EXE

// A child process (`vergence ...`) with its stdout and stderr on one pipe that the test reads.
class Child {
 public:
  // new_group: the child leads a process group of its own (as a shell's foreground job does),
  // so that a test can send a terminal's Ctrl-C to it and its children with kill(-pid, SIGINT).
  explicit Child(const std::vector<std::string>& args, bool new_group = false) {
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    std::vector<std::string> all{VERGENCE_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    if (new_group) {
      posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&attr, 0);
    }
    if (posix_spawn(&pid_, VERGENCE_EXE, &actions, &attr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0 && status_ < 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& output() const { return text_; }

  // Reads the output until `done(text)` holds or the timeout passes; returns done(text).
  bool read_until(const std::function<bool(const std::string&)>& done,
                  std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done(text_)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || out_ < 0) return false;
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      std::array<char, 4096> buffer{};
      const ssize_t n = read(out_, buffer.data(), buffer.size());
      if (n <= 0) {
        close(out_);  // the child closed its end: it has exited (or is about to)
        out_ = -1;
        return done(text_);
      }
      text_.append(buffer.data(), static_cast<std::size_t>(n));
    }
    return true;
  }
  bool read_until(const std::string& needle, std::chrono::milliseconds timeout) {
    return read_until([&](const std::string& t) { return t.find(needle) != std::string::npos; },
                      timeout);
  }

  // Reads the rest of the output and returns the exit status (-1: still running at the
  // timeout, or ended by a signal).
  int wait_exit(std::chrono::milliseconds timeout) {
    read_until([](const std::string&) { return false; }, timeout);  // until EOF or the timeout
    if (out_ >= 0) return -1;
    int status = 0;
    if (waitpid(pid_, &status, 0) != pid_) return -1;
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  int status_ = -1;
  std::string text_;
};

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in{file};
  if (!in) return {};
  return nlohmann::json::parse(in, nullptr, false);
}

int data_lines(const fs::path& file) {
  std::ifstream in{file};
  std::string line;
  int n = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') ++n;
  return n;
}

// The last simulated (or robot) time of a "run: t = T s" progress line in the text; -1 if none.
double last_progress_time(const std::string& text) {
  double t = -1.0;
  for (auto at = text.find("run: t ="); at != std::string::npos;
       at = text.find("run: t =", at + 1)) {
    double v = 0.0;
    if (std::sscanf(text.c_str() + at, "run: t = %lf", &v) == 1) t = v;
  }
  return t;
}

// --out that cannot take the outputs fails at once, exit 2, naming the path and why: a file,
// /dev/null, a folder that cannot be written (nothing is simulated first).
TEST(RunStop, OutIsCheckedBeforeTheRunStarts) {
  const fs::path dir = fresh_dir("run_out_check");
  std::ofstream{dir / "a-file"} << "not a folder\n";
  // An unwritable folder: its mode says so to a user; root writes anywhere but in /proc.
  fs::path unwritable = dir / "read-only" / "out";
  if (geteuid() == 0) {
    unwritable = "/proc/vergence-out-" + std::to_string(getpid());
  } else {
    fs::create_directories(dir / "read-only");
    chmod((dir / "read-only").c_str(), 0555);
  }
  const std::vector<std::pair<std::string, std::string>> cases{
      {(dir / "a-file").string(), "is a file"},
      {"/dev/null", "is a character device"},
      {(dir / "a-file" / "out").string(),
       "cannot be created: " + (dir / "a-file").string() + " is not a folder"},
      {unwritable.string(), "cannot be created"},
  };
  for (const auto& [out, why] : cases) {
    Child run{{"run", "--scenario", "corridor-round-trip", "--duration", "20", "--out", out}};
    const int status = run.wait_exit(60s);
    EXPECT_EQ(status, 2) << out << ": " << run.output();
    EXPECT_NE(run.output().find("--out " + out + ": " + why), std::string::npos)
        << out << ": " << run.output();
    EXPECT_EQ(run.output().find("run: t ="), std::string::npos) << "the run started: " << out;
  }
  EXPECT_FALSE(fs::exists(dir / "a-file" / "out"));
  if (geteuid() != 0) chmod((dir / "read-only").c_str(), 0755);
  // A folder that does not exist yet is fine (it is created), and nothing is left in its parent.
  Child ok{{"run", "--quiet", "--scenario", "corridor-round-trip", "--duration", "1", "--out",
            (dir / "new" / "out").string()}};
  EXPECT_EQ(ok.wait_exit(120s), 0) << ok.output();
  EXPECT_TRUE(fs::exists(dir / "new" / "out" / "metrics.json"));
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator{dir / "new"})
    entries += e.path().filename() != "out" ? 1U : 0U;
  EXPECT_EQ(entries, 0U) << "the write probe was left behind";
  fs::remove_all(dir);
}

// SIGTERM of a simulated run: the outputs are written with what was known, metrics.json says
// "interrupted": true by SIGTERM, and the exit code is 4.
TEST(RunStop, SigtermWritesWhatIsKnownAndExitsFour) {
  const fs::path dir = fresh_dir("run_sigterm");
  Child run{{"run", "--scenario", "corridor-round-trip", "--out", (dir / "out").string()}};
  // Progress lines come every 10 s of simulated time on a pipe: stop it after the first 10.
  ASSERT_TRUE(
      run.read_until([](const std::string& t) { return last_progress_time(t) >= 10.0; }, 240s))
      << run.output();
  ASSERT_EQ(kill(run.pid(), SIGTERM), 0);
  const int status = run.wait_exit(120s);
  EXPECT_EQ(status, 4) << run.output();
  EXPECT_NE(run.output().find("interrupted by SIGTERM"), std::string::npos) << run.output();
  const auto m = read_json(dir / "out" / "metrics.json");
  ASSERT_TRUE(m.is_object()) << run.output();
  EXPECT_EQ(m["interrupted"], true) << m.dump();
  EXPECT_EQ(m["interrupted_by"], "SIGTERM") << m.dump();
  EXPECT_EQ(m["head_link_lost"], false) << m.dump();
  EXPECT_GE(m["sim_time_s"].get<double>(), 10.0);
  EXPECT_LT(m["sim_time_s"].get<double>(), 200.0);  // the 240 s round trip was cut short
  EXPECT_GT(data_lines(dir / "out" / "trajectory_est.tum"), 50);
  EXPECT_GT(data_lines(dir / "out" / "trajectory_gt.tum"), 50);
  EXPECT_TRUE(fs::exists(dir / "out" / "map.yaml"));
  EXPECT_TRUE(fs::exists(dir / "out" / "report.html"));
  if (!HasFailure()) fs::remove_all(dir);
}

// The last simulated time of a vehicle's "run[NAME]: t = T s" progress line; -1 if none.
double last_vehicle_time(const std::string& text, const std::string& vehicle) {
  const std::string tag = "run[" + vehicle + "]: t =";
  double t = -1.0;
  for (auto at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
    double v = 0.0;
    if (std::sscanf(text.c_str() + at + tag.size(), "%lf", &v) == 1) t = v;
  }
  return t;
}

// A stop of the cooperative-grid run (two vehicle processes over DDS) reaches both vehicles:
// each writes its maps and its numbers as far as it got, the parent makes metrics.json
// ("interrupted": true) and report.html from them, and the exit code is 4. `ctrl_c` sends
// SIGINT to the whole process group, as a terminal does, so that the vehicles hear it twice
// (from the terminal and from their parent) and must still write.
void stop_the_campus_run(int sig, bool ctrl_c, const std::string& name) {
  const fs::path dir = fresh_dir(name);
  const fs::path out = dir / "out";
  Child run{{"run", "--scenario", "two-vehicles-campus", "--seed", "1", "--out", out.string()},
            /*new_group=*/ctrl_c};
  // Both vehicles past their first progress line (t = 2 s of the 22 s run).
  ASSERT_TRUE(run.read_until(
      [](const std::string& t) {
        return last_vehicle_time(t, "a") >= 2.0 && last_vehicle_time(t, "b") >= 2.0;
      },
      240s))
      << run.output();
  ASSERT_EQ(kill(ctrl_c ? -run.pid() : run.pid(), sig), 0);
  const int status = run.wait_exit(120s);
  const std::string signame = sig == SIGINT ? "SIGINT" : "SIGTERM";
  EXPECT_EQ(status, 4) << run.output();
  EXPECT_NE(run.output().find("interrupted by " + signame), std::string::npos) << run.output();
  const auto m = read_json(out / "metrics.json");
  ASSERT_TRUE(m.is_object()) << run.output();
  EXPECT_EQ(m["interrupted"], true) << m.dump();
  EXPECT_EQ(m["interrupted_by"], signame) << m.dump();
  EXPECT_GE(m["sim_time_s"].get<double>(), 2.0) << m.dump();
  EXPECT_LT(m["sim_time_s"].get<double>(), 22.0) << m.dump();  // cut short
  for (const std::string v : {"a", "b"}) {
    const auto vj = read_json(out / ("vehicle-" + v + ".json"));
    ASSERT_TRUE(vj.is_object()) << v << ": " << run.output();
    EXPECT_EQ(vj["interrupted"], true) << v;
    EXPECT_GT(vj["trajectory"].size(), 10U) << v;
    EXPECT_TRUE(fs::exists(out / ("vehicle-" + v + "-local.yaml"))) << v;
    EXPECT_TRUE(m["vehicles"].contains(v)) << m.dump();
  }
  EXPECT_TRUE(fs::exists(out / "report.html"));
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

TEST(RunStop, SigtermOfTheCooperativeGridRunWritesBothVehiclesOutputs) {
  stop_the_campus_run(SIGTERM, /*ctrl_c=*/false, "run_campus_sigterm");
}

TEST(RunStop, CtrlCOfTheCooperativeGridRunWritesBothVehiclesOutputs) {
  stop_the_campus_run(SIGINT, /*ctrl_c=*/true, "run_campus_ctrl_c");
}

#ifdef VERGENCE_HIL_EXE

class HilProcess : public vergence::test::HilProcess {
 public:
  explicit HilProcess(double duration_s, const std::vector<std::string>& extra = {})
      : vergence::test::HilProcess(VERGENCE_HIL_EXE, kConfig + "/robot/default.yaml", duration_s,
                                   extra) {}
};

// `count` stereo PNG pairs for `vergence run --left/--right`: one X-junction target at the
// principal point on a faint background (as in robot_path_test.cpp), the same pair copied.
void write_frames(const fs::path& dir, int count) {
  const vision::HeadModel head = vision::load_head_model(kConfig + "/robot/head-geometry.yaml");
  std::mt19937 rng{7};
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
    const std::string side = left ? "left" : "right";
    ASSERT_TRUE(cv::imwrite((dir / (side + "_0000.png")).string(), image));
    for (int k = 1; k < count; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%s_%04d.png", side.c_str(), k);
      fs::copy_file(dir / (side + "_0000.png"), dir / name);
    }
  }
}

// A session of the test's own on the emulator gives the node's heartbeat watchdog a second (a
// loaded machine can stall a process for longer than its 100 ms; these tests are about ending,
// not about real-time scheduling). The setting stays in the node's RAM after the session.
void relax_watchdog(const std::string& pty) {
  auto serial = transport::SerialTransport::open(pty);
  auto channel = transport::make_stream_channel(*serial);
  link::Client client{*channel};
  client.connect();
  bool set = false;
  for (std::size_t k = 0; k < fw::ParamTable::count(); ++k) {
    const auto info = fw::ParamTable::find(fw::ParamTable::id_at(k));
    if (info && !info->axis && std::string{info->name} == "heartbeat_timeout_s") {
      client.param_set(info->id, headlink::ParamType::float32, std::bit_cast<std::uint32_t>(1.0f));
      set = true;
    }
  }
  EXPECT_TRUE(set) << "the firmware has no heartbeat_timeout_s";
  client.disconnect();
}

// Waits, as a passive listener that does not feed the watchdog, until the node has latched the
// watchdog fault that the end of a session with enabled axes leaves.
void wait_for_the_watchdog_fault(const std::string& pty) {
  auto serial = transport::SerialTransport::open(pty);
  auto channel = transport::make_stream_channel(*serial);
  link::ClientOptions co;
  co.heartbeat = false;
  link::Client client{*channel, co};
  client.connect();
  std::mutex m;
  std::condition_variable cv;
  bool latched = false;
  const std::uint32_t bit = 1U << static_cast<unsigned>(headlink::FaultCode::watchdog_expired);
  client.subscribe<headlink::NodeStatus>(
      [&](const headlink::NodeStatus& s, const link::TelemetryMeta&) {
        std::lock_guard lock{m};
        latched = latched || (s.active_faults & bit) != 0;
        cv.notify_all();
      });
  std::unique_lock lock{m};
  EXPECT_TRUE(cv.wait_for(lock, 15s, [&] { return latched; }))
      << "the node never latched watchdog_expired after the session ended";
  lock.unlock();
  client.disconnect();
}

std::vector<std::string> robot_run_args(const std::string& pty, const fs::path& dir,
                                        const std::string& out) {
  return {"run",
          "--serial",
          pty,
          "--left",
          (dir / "left_%04d.png").string(),
          "--right",
          (dir / "right_%04d.png").string(),
          "--scenario",
          "corridor-round-trip",
          "--out",
          (dir / out).string()};
}

// `vergence run --serial` after a run: the watchdog fault the first run's session left is
// cleared (as `vergence head move` does), and the second run works as the first did.
TEST(RunStop, RunAfterARunOnTheRobotPath) {
  const fs::path dir = fresh_dir("run_after_run");
  write_frames(dir, 40);
  HilProcess hil{120.0};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  relax_watchdog(hil.pty());
  for (const char* out : {"first", "second"}) {
    auto args = robot_run_args(hil.pty(), dir, out);
    args.insert(args.end(), {"--duration", "2", "--quiet"});
    Child run{args};
    EXPECT_EQ(run.wait_exit(60s), 0) << out << ": " << run.output();
    EXPECT_TRUE(fs::exists(dir / out / "metrics.json")) << out;
    // The session's end leaves the watchdog fault latched: the next run finds it.
    wait_for_the_watchdog_fault(hil.pty());
  }
  // The run's recording holds the link's frames both ways, which `head decode` reads back.
  const auto info = vergence::test::run(std::string{VERGENCE_EXE} + " record info --json " +
                                        (dir / "first" / "run.mcap").string());
  EXPECT_EQ(info.status, 0) << info.text;
  EXPECT_NE(info.text.find("\"/headlink/frames\""), std::string::npos) << info.text;
  const auto frames = vergence::test::run(std::string{VERGENCE_EXE} + " head decode " +
                                          (dir / "first" / "run.mcap").string());
  EXPECT_EQ(frames.status, 0) << frames.text.substr(0, 2000);
  EXPECT_NE(frames.text.find(" rx 10->1 AxisStates "), std::string::npos)
      << frames.text.substr(0, 2000);
  EXPECT_NE(frames.text.find(" tx 1->10 Heartbeat "), std::string::npos)
      << frames.text.substr(0, 2000);
  EXPECT_NE(frames.text.find(" 0 framing errors"), std::string::npos)
      << frames.text.substr(frames.text.size() > 500 ? frames.text.size() - 500 : 0);
  if (!HasFailure()) fs::remove_all(dir);
}

// A fault other than the watchdog's, latched before the run (the pan motor jammed under an
// earlier `vergence head move`): the run does not clear it behind the user's back, as it does
// the watchdog fault a session leaves; it refuses to start, exit 3, naming the fault and the
// command that clears it, and nothing is simulated or written as if it had run.
TEST(RunStop, ALatchedFaultOtherThanTheWatchdogsStopsTheRunBeforeItStarts) {
  const fs::path dir = fresh_dir("run_latched_fault");
  write_frames(dir, 40);
  HilProcess hil{120.0, {"--fault", "motor_jam,axis=pan"}};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  relax_watchdog(hil.pty());
  {
    Child move{{"head", "move", "pan", "1.0", "--serial", hil.pty()}};
    ASSERT_EQ(move.wait_exit(60s), 3) << "the jammed move: " << move.output();
  }
  auto args = robot_run_args(hil.pty(), dir, "out");
  args.insert(args.end(), {"--duration", "2", "--quiet"});
  Child run{args};
  EXPECT_EQ(run.wait_exit(60s), 3) << run.output();
  EXPECT_NE(run.output().find("the head controller has latched faults: "), std::string::npos)
      << run.output();
  const bool named = run.output().find("following_error") != std::string::npos ||
                     run.output().find("overcurrent") != std::string::npos;
  EXPECT_TRUE(named) << run.output();
  EXPECT_NE(run.output().find("vergence head faults --clear"), std::string::npos) << run.output();
  EXPECT_EQ(run.output().find("run: t ="), std::string::npos) << run.output();  // never started
  EXPECT_FALSE(fs::exists(dir / "out" / "metrics.json"));
  if (!HasFailure()) fs::remove_all(dir);
}

// The emulator killed under `vergence run --serial`: the run ends within the link timeout with
// exit 3 and a message naming the link, the time and the silence; metrics.json says
// head_link_lost (and when), and the outputs hold what was known until then.
TEST(RunStop, KilledHeadControllerEndsTheRunWithExitThree) {
  const fs::path dir = fresh_dir("run_link_lost");
  write_frames(dir, 600);
  HilProcess hil{120.0};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  relax_watchdog(hil.pty());
  Child run{robot_run_args(hil.pty(), dir, "out")};
  // The first progress line comes when the pipeline runs (the head ready, the robot driving).
  ASSERT_TRUE(run.read_until("run: t =", 60s)) << run.output();
  ASSERT_EQ(kill(hil.pid(), SIGKILL), 0);
  const auto killed = std::chrono::steady_clock::now();
  const int status = run.wait_exit(60s);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_EQ(status, 3) << run.output();
  EXPECT_LT(took, 20.0) << run.output();
  EXPECT_NE(run.output().find("lost the head controller on serial:" + hil.pty() + " at t = "),
            std::string::npos)
      << run.output();
  EXPECT_NE(run.output().find("no telemetry for"), std::string::npos) << run.output();
  const auto m = read_json(dir / "out" / "metrics.json");
  ASSERT_TRUE(m.is_object()) << run.output();
  EXPECT_EQ(m["head_link_lost"], true) << m.dump();
  ASSERT_TRUE(m["head_link_lost_at_s"].is_number()) << m.dump();
  EXPECT_GT(m["head_link_lost_at_s"].get<double>(), 0.5) << m.dump();
  EXPECT_LE(m["head_link_lost_at_s"].get<double>(), m["sim_time_s"].get<double>() + 1e-6);
  EXPECT_EQ(m["interrupted"], false) << m.dump();
  EXPECT_GE(data_lines(dir / "out" / "trajectory_est.tum"), 1);  // the steps until the loss
  EXPECT_TRUE(fs::exists(dir / "out" / "map.yaml"));
  EXPECT_TRUE(fs::exists(dir / "out" / "report.html"));
  if (!HasFailure()) fs::remove_all(dir);
}

// A head axis that faults during a run (the pan motor jams 12 s into the emulator's time, when
// the pipeline is saccading): the node refuses every later saccade "faulted", and the run ends
// there with exit 3 naming the axis and the fault, its outputs written, head_faulted counted.
// Before, the run went on refusing saccades to its end and exited 0.
TEST(RunStop, AHeadAxisThatFaultsEndsTheRunWithExitThree) {
  const fs::path dir = fresh_dir("run_head_faulted");
  write_frames(dir, 600);
  HilProcess hil{120.0, {"--fault", "motor_jam,axis=pan,start_s=12"}};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  relax_watchdog(hil.pty());
  Child run{robot_run_args(hil.pty(), dir, "out")};
  const int status = run.wait_exit(120s);
  EXPECT_EQ(status, 3) << run.output();
  EXPECT_NE(run.output().find("the head controller faulted at t = "), std::string::npos)
      << run.output();
  EXPECT_NE(run.output().find("pan in fault"), std::string::npos) << run.output();
  const auto m = read_json(dir / "out" / "metrics.json");
  ASSERT_TRUE(m.is_object()) << run.output();
  EXPECT_EQ(m["head_faulted"], true) << m.dump();
  ASSERT_TRUE(m["head_faulted_at_s"].is_number()) << m.dump();
  EXPECT_EQ(m["head_link_lost"], false) << m.dump();
  EXPECT_TRUE(fs::exists(dir / "out" / "report.html"));
  if (!HasFailure()) fs::remove_all(dir);
}

// `vergence run --on-link-loss pause`: the emulator stalled (SIGSTOP) until the run says it
// has paused, then let go on (SIGCONT): the run waits, makes the head ready again (its watchdog
// has stopped every axis meanwhile) and ends as it would have, exit 0, the pause counted.
TEST(RunStop, PauseHoldsTheRunUntilTheHeadControllerIsBack) {
  const fs::path dir = fresh_dir("run_link_pause");
  write_frames(dir, 600);
  HilProcess hil{120.0};
  ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
  relax_watchdog(hil.pty());
  auto args = robot_run_args(hil.pty(), dir, "out");
  args.insert(args.end(), {"--on-link-loss", "pause", "--duration", "8"});
  Child run{args};
  ASSERT_TRUE(run.read_until("run: t =", 60s)) << run.output();
  ASSERT_EQ(kill(hil.pid(), SIGSTOP), 0);
  const bool paused = run.read_until("paused (--on-link-loss pause)", 30s);
  ASSERT_EQ(kill(hil.pid(), SIGCONT), 0);
  ASSERT_TRUE(paused) << run.output();
  EXPECT_TRUE(run.read_until("the head controller is back after", 30s)) << run.output();
  EXPECT_EQ(run.wait_exit(60s), 0) << run.output();
  const auto m = read_json(dir / "out" / "metrics.json");
  ASSERT_TRUE(m.is_object()) << run.output();
  EXPECT_EQ(m["head_link_lost"], false) << m.dump();
  EXPECT_EQ(m["head_link_pauses"], 1.0) << m.dump();
  EXPECT_GT(m["head_link_paused_s"].get<double>(), 0.0) << m.dump();
  EXPECT_GE(m["sim_time_s"].get<double>(), 8.0) << m.dump();
  if (!HasFailure()) fs::remove_all(dir);
}

// `vergence head monitor` on a node that is gone: the JSON stream says link_lost within the
// host's node-offline time (0.5 s), and monitor exits 3 after --timeout without telemetry.
TEST(RunStop, MonitorShowsTheLossAndExitsThree) {
  for (const bool json : {true, false}) {
    HilProcess hil{60.0};
    ASSERT_FALSE(hil.pty().empty()) << "vergence-hil printed no pty line: " << hil.output();
    std::vector<std::string> args{"head", "monitor", "--serial", hil.pty(), "--timeout", "3"};
    if (json) args.emplace_back("--json");
    Child monitor{args};
    // Telemetry is there: an AxisStates object, or the table counting received axis states.
    const auto receiving = [json](const std::string& t) {
      if (json) return t.find("\"AxisStates\"") != std::string::npos;
      for (auto at = t.find("axis states: "); at != std::string::npos;
           at = t.find("axis states: ", at + 1)) {
        unsigned long long n = 0;
        if (std::sscanf(t.c_str() + at, "axis states: %llu received", &n) == 1 && n > 0)
          return true;
      }
      return false;
    };
    ASSERT_TRUE(monitor.read_until(receiving, 30s)) << monitor.output();
    ASSERT_EQ(kill(hil.pid(), SIGKILL), 0);
    const auto killed = std::chrono::steady_clock::now();
    ASSERT_TRUE(
        monitor.read_until(json ? "\"event\":\"link_lost\"" : "LINK LOST: no telemetry for", 20s))
        << monitor.output();
    const double shown =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
    EXPECT_LT(shown, 2.5) << "the loss showed after " << shown << " s";  // 0.5 s on a calm machine
    const int status = monitor.wait_exit(30s);
    EXPECT_EQ(status, 3) << monitor.output();
    EXPECT_NE(monitor.output().find("lost the head controller node 10 on serial:" + hil.pty()),
              std::string::npos)
        << monitor.output();
    if (json) {
      // The event is one JSON object on its own line.
      const std::string& text = monitor.output();
      const auto at = text.rfind('\n', text.find("\"event\":\"link_lost\""));
      const auto end = text.find('\n', at + 1);
      const auto j = nlohmann::json::parse(text.substr(at + 1, end - at - 1), nullptr, false);
      ASSERT_TRUE(j.is_object()) << text.substr(at + 1, end - at - 1);
      EXPECT_EQ(j["link"], "serial:" + hil.pty());
      EXPECT_GE(j["silent_s"].get<double>(), 0.5);
    }
  }
}

#endif  // VERGENCE_HIL_EXE
#endif  // VERGENCE_EXE

}  // namespace
