// `vergence demo --serial DEV` — one scripted session with a head controller (real or
// `vergence-hil`): handshake, enable, home, a synchronised saccade, a short base drive and a
// quick stop, printing the headlink traffic it sees decoded. scripts/demo runs it against
// `vergence-hil --pty`. It grows into `vergence run` (issue 9).
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>

#include "headlink/messages.hpp"
#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/link/client.hpp"
#include "vergence/transport/connection.hpp"
#include "vergence/transport/error.hpp"

namespace {

using namespace std::chrono_literals;
using vergence::app::CommandError;
namespace link = vergence::link;
namespace transport = vergence::transport;

constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct DemoOptions {
  std::string serial;
  int baud = 1'000'000;
  double drive_s = 2.0;
};

const char* mode_name(headlink::AxisMode mode) {
  const auto i = static_cast<std::size_t>(mode);
  const auto& names = headlink::EnumTraits<headlink::AxisMode>::kNames;
  return i < names.size() ? names[i].data() : "?";
}

// The latest telemetry, shared between the receiver thread and the script.
class Latest {
 public:
  void set(const headlink::AxisStates& s) {
    std::lock_guard lock{mutex_};
    axes_ = s;
    changed_.notify_all();
  }
  void set(const headlink::Odometry& o) {
    std::lock_guard lock{mutex_};
    odometry_ = o;
  }
  std::optional<headlink::AxisStates> axes() const {
    std::lock_guard lock{mutex_};
    return axes_;
  }
  std::optional<headlink::Odometry> odometry() const {
    std::lock_guard lock{mutex_};
    return odometry_;
  }
  // Waits (bounded) until `done(axes)` holds for the latest AxisStates.
  template <class Pred>
  bool wait_for(Pred done, transport::Duration timeout) {
    std::unique_lock lock{mutex_};
    return changed_.wait_for(lock, timeout, [&] { return axes_ && done(*axes_); });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<headlink::AxisStates> axes_;
  std::optional<headlink::Odometry> odometry_;
};

void print_axes(const headlink::AxisStates& s) {
  std::printf(
      "  AxisStates seq=%-5u t=%9.3f s  pan=%7.2f° elev=%7.2f° vl=%6.2f° vr=%6.2f°  "
      "steer=%6.2f°  [%s %s %s %s %s %s]\n",
      s.seq, s.timestamp_us * 1e-6, s.position[0] * 1e-6 * kDeg, s.position[1] * 1e-6 * kDeg,
      s.position[2] * 1e-6 * kDeg, s.position[3] * 1e-6 * kDeg, s.position[4] * 1e-6 * kDeg,
      mode_name(headlink::status_mode(s.status[0])), mode_name(headlink::status_mode(s.status[1])),
      mode_name(headlink::status_mode(s.status[2])), mode_name(headlink::status_mode(s.status[3])),
      mode_name(headlink::status_mode(s.status[4])), mode_name(headlink::status_mode(s.status[5])));
}

void print_odometry(const headlink::Odometry& o) {
  std::printf("  Odometry   seq=%-5u t=%9.3f s  x=%7.3f m z=%7.3f m heading=%7.2f°\n", o.seq,
              o.timestamp_us * 1e-6, o.x_um * 1e-6, o.z_um * 1e-6, o.heading_urad * 1e-6 * kDeg);
}

bool head_settled(const headlink::AxisStates& s, const std::array<std::int32_t, 4>& target_urad,
                  std::int32_t tolerance_urad) {
  for (std::size_t i = 0; i < 4; ++i) {
    if (std::abs(s.position[i] - target_urad[i]) > tolerance_urad) return false;
    if (headlink::status_mode(s.status[i]) != headlink::AxisMode::holding) return false;
  }
  return true;
}

void run_demo(const DemoOptions& o) {
  transport::LinkSpec spec;
  spec.kind = transport::LinkSpec::Kind::serial;
  spec.target = o.serial;
  spec.baud = o.baud;
  transport::Connection connection = transport::open_connection(spec);
  link::Client client{*connection.channel};
  client.connect();

  const headlink::Hello h = client.node_hello();
  std::printf(
      "Hello from node %u: firmware %u.%u.%u, board %u, headlink %u.%u, schema %08x, "
      "boot #%u\n",
      h.node_id, h.firmware_major, h.firmware_minor, h.firmware_patch, h.board_id, h.protocol_major,
      h.protocol_minor, h.schema_hash, h.boot_counter);

  Latest latest;
  std::atomic<int> printed{0};
  client.subscribe<headlink::AxisStates>(
      [&](const headlink::AxisStates& s, const link::TelemetryMeta&) {
        latest.set(s);
        // One line in 40 (5 Hz at the default 200 Hz) keeps the output readable.
        if (s.seq % 40 == 0) {
          print_axes(s);
          ++printed;
        }
      });
  client.subscribe<headlink::Odometry>(
      [&](const headlink::Odometry& od, const link::TelemetryMeta&) {
        latest.set(od);
        if (od.seq % 100 == 0) print_odometry(od);
      });
  client.subscribe<headlink::FaultReport>(
      [&](const headlink::FaultReport& f, const link::TelemetryMeta&) {
        std::printf("  FaultReport code=%u axis=%u active=%d\n", static_cast<unsigned>(f.code),
                    static_cast<unsigned>(f.axis), f.active ? 1 : 0);
      });

  if (client.wait_for_time_sync(2, 3s)) {
    const auto sync = client.clock_sync();
    const double host_now_us = std::chrono::duration<double, std::micro>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count();
    std::printf("time sync: %zu exchanges, node - host = %.0f µs, drift %.1f ppm\n", sync.samples(),
                sync.offset_us(host_now_us), sync.drift_ppm());
  }

  std::printf("enable all axes\n");
  client.enable_axes(headlink::kAllAxes, true);
  // The node takes one request per axis per servo tick: wait until the enable has been acted on.
  const auto settled_or_unhomed = [](const headlink::AxisStates& s) {
    for (std::size_t i = 0; i < 4; ++i) {
      const auto mode = headlink::status_mode(s.status[i]);
      const bool unhomed =
          (headlink::status_faults(s.status[i]) & headlink::axis_fault::kNotHomed) != 0;
      if (mode != headlink::AxisMode::holding && !unhomed) return false;
    }
    return true;
  };
  if (!latest.wait_for(settled_or_unhomed, 3s))
    throw vergence::app::device_error("the head axes did not enable within 3 s");
  const auto axes_now = latest.axes();
  bool need_homing = false;
  for (std::size_t i = 0; i < 4; ++i)
    need_homing = need_homing || (headlink::status_faults(axes_now->status[i]) &
                                  headlink::axis_fault::kNotHomed) != 0;
  const std::array<std::int32_t, 4> home{};
  if (need_homing) {
    std::printf("home the head\n");
    client.home_axes(headlink::kHeadAxes);
    if (!latest.wait_for([&](const auto& st) { return head_settled(st, home, 20'000); }, 15s))
      throw vergence::app::device_error("the head did not finish homing within 15 s");
  }
  std::printf("head ready\n");

  const std::array<std::int32_t, 4> target{300'000, -100'000, 50'000, 50'000};  // µrad
  const auto t0 = std::chrono::steady_clock::now();
  const link::SaccadePlan plan = client.saccade(headlink::kHeadAxes, target);
  std::printf("saccade to pan 17.2°, elevation -5.7°, vergence 2.9°/2.9°: planned %.1f ms\n",
              plan.duration_us / 1000.0);
  if (!latest.wait_for([&](const auto& s) { return head_settled(s, target, 2'000); }, 5s))
    throw vergence::app::device_error("the head did not reach the saccade target within 5 s");
  const double took_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("saccade arrived (host saw it settle after %.1f ms, including telemetry latency)\n",
              took_ms);

  std::printf("base: steer 0.2 rad, drive 0.3 m/s for %.1f s\n", o.drive_s);
  client.move_axis(headlink::AxisId::steering, 200'000);
  client.set_velocity(headlink::AxisId::drive, 300'000);
  std::this_thread::sleep_for(std::chrono::duration<double>{o.drive_s});
  client.quick_stop(headlink::kAllAxes);
  std::this_thread::sleep_for(300ms);
  if (auto od = latest.odometry()) print_odometry(*od);
  if (auto ax = latest.axes()) print_axes(*ax);

  const auto stats = client.stream_stats(headlink::MessageId::axis_states);
  std::printf("AxisStates: %llu received, %llu lost in %llu gaps\n",
              static_cast<unsigned long long>(stats.received),
              static_cast<unsigned long long>(stats.lost),
              static_cast<unsigned long long>(stats.gaps));
  if (stats.received == 0) throw vergence::app::device_error("no telemetry arrived");
  client.enable_axes(headlink::kAllAxes, false);
  client.disconnect();
}

const vergence::app::CommandRegistration kDemo{
    "demo", [](CLI::App& top) {
      auto* c = top.add_subcommand(
          "demo",
          "A scripted session with a head controller: handshake, home, saccade, drive, stop");
      auto o = std::make_shared<DemoOptions>();
      c->add_option("--serial", o->serial,
                    "serial device or pty of the head controller "
                    "(scripts/demo starts `vergence-hil --pty`)")
          ->required();
      c->add_option("--baud", o->baud, "serial baud rate")
          ->capture_default_str()
          ->check(vergence::app::unsigned_integer(50, 12'000'000));
      c->add_option("--drive-time", o->drive_s, "seconds of base motion")
          ->capture_default_str()
          ->check(vergence::app::finite_number(0.0, 60.0));
      c->callback([o] {
        try {
          run_demo(*o);
        } catch (const link::ClientError& e) {
          throw vergence::app::device_error(e.what());
        } catch (const transport::LinkError& e) {
          throw vergence::app::device_error(e.what());
        }
      });
    }};

}  // namespace
