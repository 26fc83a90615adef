// Processor-in-the-loop: the real head-controller image (bootloader + head-controller-pil) in
// QEMU's netduinoplus2, its headlink stream on USART1, its servo I/O on USART2 in lockstep with
// a plant on this side, and the insn_counter plugin counting guest instructions per servo tick.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>
#include <string>
#include <type_traits>
#include <vector>

#include "headlink/image.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"
#include "qemu_target.hpp"
#include "vergence/fw/controller.hpp"

namespace {

namespace fs = std::filesystem;
using vergence::pil::QemuTarget;

constexpr std::size_t kAxes = 6;
constexpr double kDt = 1e-4;  // one servo tick at 10 kHz
// Issue #4's budget: at most 1,500 guest instructions in every servo tick with the six axes
// and their trajectories running, the ticks that take and start motions and the watchdog's
// stop included. History at -Os (docs/firmware.md has the details): 2,695 at worst on
// 2026-12-14, 1,738 on 2026-12-15 over the moving ticks only; 1,426 on 2026-12-15 (third
// session) over every tick, the watchdog's stop of all six axes the costliest.
constexpr std::uint64_t kInstructionBudget = 1500;

// One joint per axis: J θ'' = k·duty − b·θ' (a DC motor at the joint, time constant J/b).
struct Joint {
  double position_rad = 0.0;
  double velocity_rad_s = 0.0;
  double accel_per_duty = 3000.0;  // rad/s² at full duty (k/J)
  double damping_per_s = 100.0;    // b/J: full duty settles at 30 rad/s
  void step(double duty) {
    velocity_rad_s += (accel_per_duty * duty - damping_per_s * velocity_rad_s) * kDt;
    position_rad += velocity_rad_s * kDt;
  }
};

struct Plant {
  std::array<Joint, kAxes> joints{};
  std::array<double, kAxes> counts_per_rad{};
  std::array<std::int16_t, kAxes> duty{};
  std::uint32_t gpio_out = 0;

  Plant() {
    const auto cfg = vergence::fw::default_axis_configs();
    for (std::size_t i = 0; i < kAxes; ++i)
      counts_per_rad[i] = cfg[i].counts_per_rad();
    joints[5].damping_per_s = 40.0;  // the drive wheel: 75 rad/s at full duty
  }
  std::array<std::uint16_t, kAxes> counts() const {
    std::array<std::uint16_t, kAxes> c{};
    for (std::size_t i = 0; i < kAxes; ++i) {
      const auto n =
          static_cast<std::int64_t>(std::llround(joints[i].position_rad * counts_per_rad[i]));
      c[i] = static_cast<std::uint16_t>(static_cast<std::uint64_t>(n) & 0xFFFFu);
    }
    return c;
  }
  void step() {
    for (std::size_t i = 0; i < kAxes; ++i) {
      const bool enabled = (gpio_out & (1u << i)) != 0;
      joints[i].step(enabled ? duty[i] / 32767.0 : 0.0);
    }
  }
};

// The firmware preset's build directory (cache variable VERGENCE_FIRMWARE_DIR); the
// environment variable of the same name overrides it for one run.
std::string firmware_dir() {
  const char* env = std::getenv("VERGENCE_FIRMWARE_DIR");
  return env != nullptr && *env != '\0' ? env : VERGENCE_FIRMWARE_DIR;
}

std::uint64_t symbol_address(const std::string& elf, const std::string& name) {
  const std::string cmd = "arm-none-eabi-nm " + elf;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return 0;
  char line[512];
  std::uint64_t addr = 0;
  while (std::fgets(line, sizeof line, p) != nullptr) {
    char sym[400] = {};
    unsigned long long a = 0;
    char type = 0;
    if (std::sscanf(line, "%llx %c %399s", &a, &type, sym) == 3 && name == sym) addr = a & ~1ull;
  }
  ::pclose(p);
  return addr;
}

class Pil : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = firmware_dir();
    boot_elf_ = dir + "/bootloader.elf";
    app_elf_ = dir + "/head-controller-pil.elf";
    app_bin_ = dir + "/head-controller-pil.bin";
    for (const auto& f : {boot_elf_, app_elf_, app_bin_}) {
      ASSERT_TRUE(fs::exists(f)) << f << " is missing: build the firmware preset first "
                                 << "(cmake --preset firmware && cmake --build --preset firmware),"
                                 << " or point VERGENCE_FIRMWARE_DIR at its build directory";
    }
    work_ = fs::temp_directory_path() / ("vergence-pil-" + std::to_string(::getpid()));
    fs::create_directories(work_);
    counts_path_ = (work_ / "insns.txt").string();
  }
  void TearDown() override {
    qemu_.reset();
    if (HasFailure()) {
      std::printf("PIL work directory kept for inspection: %s\n", work_.c_str());
      return;
    }
    std::error_code ec;
    fs::remove_all(work_, ec);
  }

  void start(bool count_instructions, const std::string& app_bin) {
    vergence::pil::QemuOptions o;
    o.kernel_elf = boot_elf_;
    o.app_bin = app_bin;
    o.work_dir = work_.string();
    if (count_instructions) {
      const auto begin = symbol_address(app_elf_, "pil_tick_begin");
      const auto end = symbol_address(app_elf_, "pil_tick_end");
      ASSERT_NE(begin, 0u) << "pil_tick_begin not found in " << app_elf_;
      ASSERT_NE(end, 0u);
      char arg[512];
      std::snprintf(arg, sizeof arg, "%s,begin=0x%llx,end=0x%llx,out=%s", VERGENCE_PIL_PLUGIN,
                    static_cast<unsigned long long>(begin), static_cast<unsigned long long>(end),
                    counts_path_.c_str());
      o.plugin = arg;
      // VERGENCE_PIL_PROFILE=FILE: also per-PC counts of the whole run (insn_counter.c).
      const char* profile = std::getenv("VERGENCE_PIL_PROFILE");
      if (profile != nullptr && *profile != '\0') o.plugin += std::string(",profile=") + profile;
      // VERGENCE_PIL_WORST=FILE (VERGENCE_PIL_WORST_AFTER=N, VERGENCE_PIL_WORST_BEFORE=M): the
      // trace of the costliest tick after the N-th and before the M-th, one PC a line.
      const char* worst = std::getenv("VERGENCE_PIL_WORST");
      if (worst != nullptr && *worst != '\0') {
        o.plugin += std::string(",worst=") + worst;
        const char* after = std::getenv("VERGENCE_PIL_WORST_AFTER");
        if (after != nullptr && *after != '\0') o.plugin += std::string(",worst_after=") + after;
        const char* before = std::getenv("VERGENCE_PIL_WORST_BEFORE");
        if (before != nullptr && *before != '\0')
          o.plugin += std::string(",worst_before=") + before;
      }
    }
    qemu_ = std::make_unique<QemuTarget>(o);
    const std::string err = qemu_->start();
    ASSERT_TRUE(err.empty()) << err;
  }

  template <headlink::Message M>
  void send(const M& m) {
    std::array<std::uint8_t, headlink::stream::kMaxEncodedBytes> buf{};
    const auto r = headlink::stream::encode_message(m, headlink::kHostNodeId,
                                                    headlink::kDefaultHeadNodeId, buf);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(qemu_->send_host(std::span<const std::uint8_t>(buf.data(), r.value)));
  }

  // Takes whatever the node sent and decodes Hello/NodeStatus into the fixture.
  void drain_host(std::chrono::milliseconds wait = std::chrono::milliseconds(0)) {
    const auto bytes = qemu_->receive_host(wait);
    deframer_.push(bytes, 0, [&](const headlink::Envelope& e) {
      ++messages_;
      headlink::dispatch(e.message_id, e.payload, [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, headlink::Hello>) {
          node_hello_ = m;
          ++hellos_;
        } else if constexpr (std::is_same_v<M, headlink::Ack>) {
          acks_.push_back(m);
        } else if constexpr (std::is_same_v<M, headlink::SaccadePlanned>) {
          planned_.push_back(m);
        } else if constexpr (std::is_same_v<M, headlink::AxisStates>) {
          last_states_ = m;
          ++states_;
        } else if constexpr (std::is_same_v<M, headlink::NodeStatus>) {
          last_status_ = m;
          ++statuses_;
        } else if constexpr (std::is_same_v<M, headlink::BootAck>) {
          boot_acks_.push_back(m);
        }
      });
    });
  }

  // One lockstep servo tick: counts out, duties back, plant integrated.
  void tick() {
    std::array<std::uint8_t, 19> f{};
    f[0] = 0xA5;
    f[1] = seq_;
    const auto c = plant_.counts();
    for (std::size_t i = 0; i < kAxes; ++i) {
      f[2 + 2 * i] = static_cast<std::uint8_t>(c[i]);
      f[3 + 2 * i] = static_cast<std::uint8_t>(c[i] >> 8);
    }
    std::uint8_t sum = 0;
    for (std::size_t i = 1; i < 18; ++i)
      sum = static_cast<std::uint8_t>(sum + f[i]);
    f[18] = sum;
    ASSERT_TRUE(qemu_->send_plant(f));
    // Keep reading the headlink side while waiting: QEMU's USART writes are synchronous, so a
    // host socket left full would stall the guest, and with it the plant reply.
    std::vector<std::uint8_t> r;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (r.size() < 19 && std::chrono::steady_clock::now() < deadline) {
      const auto more = qemu_->receive_plant(19 - r.size(), std::chrono::milliseconds(2));
      r.insert(r.end(), more.begin(), more.end());
      drain_host();
    }
    ASSERT_EQ(r.size(), 19u) << "no plant reply for tick " << ticks_ << " (see "
                             << qemu_->log_path() << ")";
    ASSERT_EQ(r[0], 0x5A);
    ASSERT_EQ(r[1], seq_);
    std::uint8_t rsum = 0;
    for (std::size_t i = 1; i < 18; ++i)
      rsum = static_cast<std::uint8_t>(rsum + r[i]);
    ASSERT_EQ(rsum, r[18]);
    for (std::size_t i = 0; i < kAxes; ++i) {
      plant_.duty[i] = static_cast<std::int16_t>(r[2 + 2 * i] | (r[3 + 2 * i] << 8));
    }
    plant_.gpio_out = std::uint32_t{r[14]} | (std::uint32_t{r[15]} << 8) |
                      (std::uint32_t{r[16]} << 16) | (std::uint32_t{r[17]} << 24);
    plant_.step();
    ++seq_;
    ++ticks_;
  }

  // n ticks; a heartbeat every 20 ms of firmware time when `heartbeats`.
  void run(int n, bool heartbeats, std::vector<std::size_t>* moving_ticks = nullptr) {
    for (int k = 0; k < n; ++k) {
      if (heartbeats && ticks_ % 200 == 0) {
        headlink::Heartbeat hb;
        hb.seq = heartbeat_seq_++;
        send(hb);
      }
      tick();
      if (::testing::Test::HasFatalFailure()) return;
      if (moving_ticks != nullptr) {
        bool moving = false;
        for (std::size_t i = 0; i < 5; ++i)
          moving = moving || std::abs(plant_.joints[i].velocity_rad_s) > 0.05;
        if (moving) moving_ticks->push_back(ticks_);
      }
    }
  }

  std::string boot_elf_, app_elf_, app_bin_, counts_path_;
  fs::path work_;
  std::unique_ptr<QemuTarget> qemu_;
  headlink::stream::Deframer deframer_;
  headlink::Hello node_hello_{};
  int hellos_ = 0;
  int messages_ = 0;
  std::vector<headlink::Ack> acks_;
  std::vector<headlink::SaccadePlanned> planned_;
  headlink::AxisStates last_states_{};
  int states_ = 0;
  headlink::NodeStatus last_status_{};
  int statuses_ = 0;
  std::vector<headlink::BootAck> boot_acks_;

  // Drains the headlink side (no plant ticks) until pred() or ~5 s of wall time.
  template <class Pred>
  bool wait_for(Pred pred) {
    for (int i = 0; i < 100 && !pred(); ++i)
      drain_host(std::chrono::milliseconds(50));
    return pred();
  }

  // The Ack of the command with this tag, if it arrived.
  const headlink::Ack* ack_for(std::uint16_t tag) const {
    for (const auto& a : acks_) {
      if (a.tag == tag) return &a;
    }
    return nullptr;
  }
  Plant plant_;
  std::uint8_t seq_ = 0;
  std::size_t ticks_ = 0;
  std::uint32_t heartbeat_seq_ = 0;
};

TEST_F(Pil, HelloSaccadeBaseMoveWatchdogAndInstructionsPerTick) {
  start(/*count_instructions=*/true, app_bin_);
  ASSERT_FALSE(HasFatalFailure());

  // The bootloader checked the image and started it: the application greets first.
  for (int i = 0; i < 50 && hellos_ == 0; ++i)
    drain_host(std::chrono::milliseconds(100));
  ASSERT_GE(hellos_, 1) << "no Hello from the node (see " << qemu_->log_path() << ")";
  headlink::Hello host_hello;
  host_hello.node_id = headlink::kHostNodeId;
  host_hello.schema_hash = headlink::kSchemaHash;
  send(host_hello);
  // The guest runs only as the plant's frames arrive (-icount, no sleeping), and QEMU hands
  // the socket's bytes to the USART on its own schedule: give it ticks until the answer is out.
  for (int i = 0; i < 50 && hellos_ < 2; ++i) {
    run(20, true);
    ASSERT_FALSE(HasFatalFailure());
    drain_host(std::chrono::milliseconds(20));
  }
  ASSERT_GE(hellos_, 2) << "the node did not answer the host's Hello";
  EXPECT_EQ(
      headlink::check_compatible(headlink::local_version(), headlink::version_of(node_hello_)),
      headlink::Error::ok)
      << headlink::describe_mismatch(headlink::local_version(), headlink::version_of(node_hello_))
             .view();
  EXPECT_EQ(node_hello_.board_id, 1);
  EXPECT_EQ(node_hello_.node_id, headlink::kDefaultHeadNodeId);
  EXPECT_EQ(node_hello_.firmware_major, VERGENCE_VERSION_MAJOR);
  EXPECT_EQ(node_hello_.firmware_minor, VERGENCE_VERSION_MINOR);

  // Enable every axis, then a saccade of the four head axes and a base move (steering to a
  // position, drive wheel at a velocity), all through headlink, with heartbeats throughout.
  headlink::EnableAxes enable;
  enable.tag = 1;
  enable.axis_mask = headlink::kAllAxes;
  enable.enable = true;
  send(enable);
  run(300, true);
  ASSERT_FALSE(HasFatalFailure());
  drain_host(std::chrono::milliseconds(100));
  ASSERT_NE(ack_for(1), nullptr) << "no Ack for EnableAxes";
  EXPECT_EQ(ack_for(1)->code, headlink::AckCode::ok);

  headlink::Saccade saccade;
  saccade.tag = 2;
  saccade.axis_mask = headlink::kHeadAxes;
  saccade.target = {500'000, -300'000, 200'000, 200'000};  // µrad
  send(saccade);
  headlink::MoveAxis steer;
  steer.tag = 3;
  steer.axis = headlink::AxisId::steering;
  steer.target = 300'000;
  send(steer);
  const double wheel_radius_m = vergence::fw::OdometryConfig{}.wheel_radius_m;
  headlink::SetVelocity drive;
  drive.tag = 4;
  drive.axis = headlink::AxisId::drive;
  drive.velocity = static_cast<std::int32_t>(std::lround(10.0 * wheel_radius_m * 1e6));  // µm/s
  send(drive);
  // Ticks only while the node has not answered all three: its main loop plans and posts them
  // between two ticks, so the ticks that take and start the motions are the same in every run
  // (with the host's frames landing between ticks at random, the counts of those ticks
  // varied). The saccade's four axes then start in one tick and the steering in the next (at
  // most four profiles start in one tick). A tick every 100 ms: the main loop sleeps until an
  // interrupt, and the byte that completes a frame may come in just before it does (on the board
  // the next tick wakes it).
  const auto answered = [&] {
    return !planned_.empty() && ack_for(3) != nullptr && ack_for(4) != nullptr;
  };
  for (int i = 0; i < 200 && !answered(); ++i) {
    drain_host(std::chrono::milliseconds(20));
    if (!answered() && i % 5 == 4) {
      tick();
      ASSERT_FALSE(HasFatalFailure());
    }
  }
  ASSERT_FALSE(planned_.empty()) << "no SaccadePlanned (" << messages_
                                 << " messages from the node, " << acks_.size() << " Acks; see "
                                 << qemu_->log_path() << ")";
  ASSERT_NE(ack_for(3), nullptr) << "no Ack for MoveAxis";
  ASSERT_NE(ack_for(4), nullptr) << "no Ack for SetVelocity";

  std::vector<std::size_t> moving;
  const std::size_t motion_start = ticks_;
  run(8000, true, &moving);
  ASSERT_FALSE(HasFatalFailure());
  drain_host(std::chrono::milliseconds(100));
  ASSERT_FALSE(planned_.empty()) << "no SaccadePlanned";
  EXPECT_EQ(planned_.back().code, headlink::AckCode::ok);
  EXPECT_GT(planned_.back().duration_us, 0u);
  ASSERT_NE(ack_for(3), nullptr);
  EXPECT_EQ(ack_for(3)->code, headlink::AckCode::ok);
  ASSERT_NE(ack_for(4), nullptr);
  EXPECT_EQ(ack_for(4)->code, headlink::AckCode::ok);
  const std::array<double, 5> targets{0.5, -0.3, 0.2, 0.2, 0.3};
  for (std::size_t i = 0; i < targets.size(); ++i) {
    EXPECT_NEAR(plant_.joints[i].position_rad, targets[i], 0.01) << "axis " << i;
    EXPECT_NEAR(plant_.joints[i].velocity_rad_s, 0.0, 0.05) << "axis " << i;
  }
  EXPECT_NEAR(plant_.joints[5].velocity_rad_s, 10.0, 0.5) << "drive wheel velocity";
  // Telemetry says the same: AxisStates positions in µrad.
  ASSERT_GT(states_, 10) << "no AxisStates telemetry";
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(last_states_.position[i] * 1e-6, targets[i], 0.01) << "telemetry, axis " << i;
  }

  // The host goes silent: within the watchdog's 100 ms and the quick stop the wheel stops.
  run(5000, false);
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_NEAR(plant_.joints[5].velocity_rad_s, 0.0, 0.2) << "drive still turning without heartbeat";
  drain_host(std::chrono::milliseconds(100));
  EXPECT_EQ(last_status_.mode, headlink::NodeMode::safe_stop)
      << "the node does not report safe stop";
  for (std::size_t i = 0; i < kAxes; ++i) {
    EXPECT_NEAR(plant_.joints[i].velocity_rad_s, 0.0, 0.2) << "axis " << i;
  }

  qemu_->stop();
  std::ifstream in(counts_path_);
  std::vector<std::uint64_t> per_tick;
  for (std::uint64_t v = 0; in >> v;)
    per_tick.push_back(v);
  ASSERT_GE(per_tick.size(), ticks_) << "the plugin saw fewer ticks than were run";
  ASSERT_FALSE(moving.empty());
  // Every tick from the motion commands to the end of the watchdog stop (index = tick number
  // - 1): the ticks that take and start the motions, those in which the joints move, the
  // holds and the drive's ramp, and the stop. VERGENCE_PIL_DUMP=FILE writes them as
  // "tick count" lines.
  std::uint64_t max = 0, sum = 0, max_moving = 0;
  std::size_t n = 0, worst_tick = 0;
  std::FILE* dump = nullptr;
  if (const char* path = std::getenv("VERGENCE_PIL_DUMP"); path != nullptr && *path != '\0')
    dump = std::fopen(path, "w");
  for (std::size_t t = motion_start + 1; t <= ticks_; ++t) {
    const std::uint64_t count = per_tick[t - 1];
    if (count > max) {
      max = count;
      worst_tick = t;
    }
    sum += count;
    ++n;
    if (dump != nullptr)
      std::fprintf(dump, "%zu %llu\n", t, static_cast<unsigned long long>(count));
  }
  if (dump != nullptr) std::fclose(dump);
  std::uint64_t sum_moving = 0;
  for (const std::size_t t : moving) {
    max_moving = std::max(max_moving, per_tick[t - 1]);
    sum_moving += per_tick[t - 1];
  }
  ASSERT_GT(n, 10000u);
  std::printf(
      "instructions_per_tick=%llu (max over %zu ticks from the motion commands to the end of the "
      "watchdog stop, at tick %zu; mean %.1f)\n",
      static_cast<unsigned long long>(max), n, worst_tick - motion_start,
      static_cast<double>(sum) / static_cast<double>(n));
  std::printf(
      "instructions_per_tick_moving=%llu (max over the %zu ticks in which a joint moves; mean "
      "%.1f)\n",
      static_cast<unsigned long long>(max_moving), moving.size(),
      static_cast<double>(sum_moving) / static_cast<double>(moving.size()));
  EXPECT_LE(max, kInstructionBudget)
      << "a servo tick is over issue #4's budget of " << kInstructionBudget
      << " instructions (VERGENCE_PIL_WORST=FILE writes that tick's trace; docs/firmware.md)";
}

// The bootloader checks the slot before it jumps: a damaged application is not started, and
// the bootloader stays reachable over headlink.
TEST_F(Pil, BootloaderRefusesADamagedImageAndStaysReachable) {
  std::vector<std::uint8_t> img;
  {
    std::ifstream in(app_bin_, std::ios::binary);
    img.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(img.size(), 8192u);
  img[5000] ^= 0x01;  // one bit in the code
  const std::string damaged = (work_ / "damaged.bin").string();
  {
    std::ofstream out(damaged, std::ios::binary);
    out.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
  }
  start(false, damaged);
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(wait_for([&] { return statuses_ > 0 && hellos_ > 0; }))
      << "no Hello/NodeStatus from the bootloader (see " << qemu_->log_path() << ")";
  EXPECT_EQ(last_status_.mode, headlink::NodeMode::bootloader);
  EXPECT_NE(node_hello_.capabilities & headlink::capability::kBootloader, 0u);
  headlink::BootJump jump;
  jump.tag = 9;
  send(jump);
  ASSERT_TRUE(wait_for([&] { return !boot_acks_.empty(); })) << "no BootAck for BootJump";
  EXPECT_EQ(boot_acks_.back().tag, 9);
  EXPECT_EQ(boot_acks_.back().error, headlink::BootError::bad_image);
  EXPECT_EQ(boot_acks_.back().detail, static_cast<std::uint32_t>(headlink::image::Check::bad_crc));
}

TEST_F(Pil, BootloaderStaysWhenTheSlotIsEmpty) {
  start(false, "");
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(wait_for([&] { return statuses_ > 0; })) << "no NodeStatus from the bootloader";
  EXPECT_EQ(last_status_.mode, headlink::NodeMode::bootloader);
  headlink::BootJump jump;
  jump.tag = 3;
  send(jump);
  ASSERT_TRUE(wait_for([&] { return !boot_acks_.empty(); }));
  EXPECT_EQ(boot_acks_.back().error, headlink::BootError::bad_image);
  EXPECT_EQ(boot_acks_.back().detail,
            static_cast<std::uint32_t>(headlink::image::Check::bad_magic));
}

// BootEnter to the running application: it acks, resets, and the bootloader takes over even
// though the image is valid (the boot request survives the reset).
TEST_F(Pil, ApplicationEntersTheBootloaderOnRequest) {
  start(false, app_bin_);
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(wait_for([&] { return hellos_ > 0; })) << "no Hello from the application";
  headlink::BootEnter enter;
  enter.tag = 21;
  send(enter);
  // The application's clock is the plant's: tick until the ack and the reset.
  for (int i = 0; i < 400 && boot_acks_.empty(); ++i) {
    tick();
    ASSERT_FALSE(HasFatalFailure());
    drain_host();
  }
  ASSERT_FALSE(boot_acks_.empty()) << "no BootAck for BootEnter";
  EXPECT_EQ(boot_acks_.back().tag, 21);
  EXPECT_EQ(boot_acks_.back().error, headlink::BootError::ok);
  // 20 ms of firmware time later the application resets into the bootloader. The plant frames
  // that are not answered any more are expected: the bootloader does not serve the plant.
  auto in_bootloader = [&] {
    return statuses_ > 0 && last_status_.mode == headlink::NodeMode::bootloader;
  };
  statuses_ = 0;
  for (int i = 0; i < 400 && !in_bootloader(); ++i) {
    std::array<std::uint8_t, 19> f{};
    f[0] = 0xA5;
    f[1] = seq_++;
    std::uint8_t sum = 0;
    for (std::size_t k = 1; k < 18; ++k)
      sum = static_cast<std::uint8_t>(sum + f[k]);
    f[18] = sum;
    qemu_->send_plant(f);
    qemu_->receive_plant(19, std::chrono::milliseconds(5));
    drain_host();
  }
  ASSERT_TRUE(wait_for([&] {
    return statuses_ > 0 && last_status_.mode == headlink::NodeMode::bootloader;
  })) << "the bootloader did not take over after BootEnter: "
      << statuses_ << " NodeStatus, last mode " << static_cast<int>(last_status_.mode) << ", "
      << hellos_ << " Hello, last capabilities " << node_hello_.capabilities;
}

}  // namespace
