// `vergence head ...` — the head controller from the command line. Every command talks over
// `--can IFACE`, `--usb [VID:PID[:SERIAL]]` or `--serial DEV`; the logic is in vergence::link.
#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "headlink/faults.hpp"
#include "headlink/messages.hpp"
#include "headlink/params.hpp"
#include "headlink/units.hpp"
#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/app/link_options.hpp"
#include "vergence/app/nearest_names.hpp"
#include "vergence/gpio/lines.hpp"
#include "vergence/link/client.hpp"
#include "vergence/link/decode.hpp"
#include "vergence/link/params.hpp"
#include "vergence/link/updater.hpp"
#include "vergence/transport/connection.hpp"
#include "vergence/transport/error.hpp"
#include "vergence/transport/socketcan.hpp"
#include "vergence/transport/usb.hpp"

namespace {

using namespace std::chrono_literals;
using vergence::app::CommandError;
namespace link = vergence::link;
namespace transport = vergence::transport;

using vergence::app::add_link_options;
using vergence::app::LinkOptions;
using vergence::app::open_session;
using vergence::app::unsigned_integer;

// Every head command: a refusal, a timeout or a lost link is the device's (Exit::device).
template <class F>
void run(F&& f) {
  try {
    f();
  } catch (const link::ClientError& e) {
    throw vergence::app::device_error(e.what());
  } catch (const transport::LinkError& e) {
    throw vergence::app::device_error(e.what());
  }
}

std::optional<headlink::AxisId> axis_of(const std::string& name) {
  const auto& names = headlink::EnumTraits<headlink::AxisId>::kNames;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<headlink::AxisId>(i);
  return std::nullopt;
}

headlink::AxisId axis_or_throw(const std::string& name) {
  if (auto a = axis_of(name)) return *a;
  throw vergence::app::usage_error(
      "unknown axis '" + name +
      "' (expected pan, elevation, vergence_left, vergence_right, steering, drive)");
}

std::uint8_t mask_of(const std::vector<std::string>& names, std::uint8_t all) {
  if (names.empty()) return all;
  std::uint8_t mask = 0;
  for (const auto& n : names)
    mask = static_cast<std::uint8_t>(mask | headlink::axis_bit(axis_or_throw(n)));
  return mask;
}

std::int32_t micro(double value) {
  if (const auto wire = headlink::units::to_micro_checked(value)) return *wire;
  throw vergence::app::usage_error("value " + std::to_string(value) +
                                   " is out of range (at most ±2100 rad or m)");
}

template <class E>
std::string name_of(E e) {
  const auto i = static_cast<std::size_t>(e);
  const auto& names = headlink::EnumTraits<E>::kNames;
  return i < names.size() ? std::string{names[i]} : std::to_string(i);
}

// A parameter on the command line: its catalogue name ("pan.max_velocity_rad_s") or its id
// (0 to 65534, one the catalogue does not know included); the text becomes the id. An unknown
// name is refused with the nearest known ones.
CLI::Validator param_id_or_name() {
  return CLI::Validator{
      [](std::string& text) -> std::string {
        if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
          if (!vergence::app::detail::parse_unsigned(text, 65534))
            return "must be a parameter id from 0 to 65534 or a parameter name, got '" + text + "'";
          return {};
        }
        if (const auto p = headlink::find_param(std::string_view{text})) {
          text = std::to_string(p->id);
          return {};
        }
        std::vector<std::string> names;
        for (std::size_t k = 0; k < headlink::kParamCount; ++k)
          names.emplace_back(headlink::param_at(k).name().view());
        return "unknown parameter '" + text + "' (" + vergence::app::nearest_names(text, names) +
               "; `vergence head params dump` lists every one)";
      },
      "NAME|ID"};
}

// "264 float32 2.5 (pan.max_velocity_rad_s, rad/s)": id, type and value, then what the
// catalogue says the parameter is (nothing for an id it does not know).
void print_param(int id, const headlink::ParamValue& v) {
  std::string what;
  if (const auto p = headlink::find_param(static_cast<std::uint16_t>(id))) {
    what = " (" + std::string{p->name().view()};
    if (!p->spec->unit.empty()) what += ", " + std::string{p->spec->unit};
    what += ")";
  }
  std::printf("%d %s %s%s\n", id, name_of(v.type).c_str(),
              link::format_param({v.type, v.raw}).c_str(), what.c_str());
}

std::string fault_list(std::uint32_t bits) {
  const auto names = headlink::active_fault_names(bits);
  return names.view().empty() ? "none" : std::string{names.view()};
}

// Waits (bounded) for the first message of type M from the node.
template <class M>
std::optional<M> first(link::Client& client, transport::Duration timeout) {
  std::mutex m;
  std::condition_variable cv;
  std::optional<M> got;
  const int id = client.subscribe<M>([&](const M& msg, const link::TelemetryMeta&) {
    std::lock_guard lock{m};
    if (!got) got = msg;
    cv.notify_all();
  });
  {
    std::unique_lock lock{m};
    cv.wait_for(lock, timeout, [&] { return got.has_value(); });
  }
  client.unsubscribe(id);
  std::lock_guard lock{m};
  return got;
}

// One-shot motion from the command line. The head controller's watchdog stops every axis
// heartbeat_timeout_s (0.1 s) after the last heartbeat, that is right after a command exits, and
// latches watchdog_expired. So the motion commands (move, saccade, home) first clear that fault
// if the previous command left it, enable the axes they drive if they are off (not home: the
// firmware homes idle axes, and an axis that homes on its index cannot be enabled before), keep
// the session (and its heartbeat) until the outcome is known, plus --hold seconds, and exit
// with it: 0 when every axis got there (where each ended is printed), Exit::device naming the
// fault and where each axis stopped when one did not. For continuous control, a program keeps
// one session (vergence::link::Client, or `vergence run`).
// FaultClear for one code (or all). The node refuses to clear watchdog_expired while it has not
// heard a heartbeat within its timeout, and a new session's first heartbeats may still be on
// their way: the refusal is retried for a few heartbeat periods before it stands.
void clear_faults(link::Client& client, std::optional<headlink::FaultCode> code = std::nullopt) {
  for (int attempt = 0;; ++attempt) {
    std::this_thread::sleep_for(50ms);
    try {
      if (code) {
        client.fault_clear(static_cast<std::uint16_t>(*code));
      } else {
        client.fault_clear();
      }
      return;
    } catch (const link::ClientError& e) {
      if (e.kind() != link::ClientError::Kind::refused || attempt >= 5) throw;
    }
  }
}

// An axis has arrived when the node holds it (its profile has ended) within this of the target.
// The firmware has no arrival tolerance of its own (its position loop settles to a few encoder
// counts, 1e-4 rad on the default head); 1 mrad is what the vision's fixation needs.
constexpr double kArrivalToleranceRad = 1e-3;
constexpr std::int32_t kArrivalToleranceWire = 1000;  // µrad (µm on drive)
// An axis held off its target this long after its profile ended has not arrived.
constexpr auto kSettleTime = 500ms;
// No AxisStates for this long (the node sends 100 a second): the node or the link is gone.
constexpr auto kTelemetrySilence = 1s;  // (the message below says so)

// The session's latest AxisStates and the faults the node reported since the command started.
class MotionWatch {
 public:
  explicit MotionWatch(link::Client& client) : client_(client) {
    states_id_ = client.subscribe<headlink::AxisStates>(
        [this](const headlink::AxisStates& m, const link::TelemetryMeta&) {
          std::lock_guard lock{m_};
          latest_ = m;
          ++count_;
          cv_.notify_all();
        });
    faults_id_ = client.subscribe<headlink::FaultReport>(
        [this](const headlink::FaultReport& m, const link::TelemetryMeta&) {
          std::lock_guard lock{m_};
          if (m.active) reports_.push_back(m);
        });
  }
  ~MotionWatch() {
    client_.unsubscribe(states_id_);
    client_.unsubscribe(faults_id_);
  }
  MotionWatch(const MotionWatch&) = delete;
  MotionWatch& operator=(const MotionWatch&) = delete;

  // AxisStates received so far.
  std::uint64_t count() const {
    std::lock_guard lock{m_};
    return count_;
  }
  // Waits for an AxisStates received after the first `after` ones for which done(states)
  // holds. Returns it with true, or the latest with false once `deadline` passes. Throws
  // Exit::device when none arrives for kTelemetrySilence.
  template <class Done>
  std::pair<headlink::AxisStates, bool> wait(std::uint64_t after,
                                             transport::SteadyClock::time_point deadline,
                                             Done&& done) {
    std::unique_lock lock{m_};
    std::uint64_t seen = 0;
    auto last_rx = transport::SteadyClock::now();
    for (;;) {
      const auto silent_at = last_rx + kTelemetrySilence;
      cv_.wait_until(lock, std::min(deadline, silent_at), [&] { return count_ != seen; });
      const auto now = transport::SteadyClock::now();
      if (count_ != seen) {
        seen = count_;
        last_rx = now;
        if (count_ > after && done(latest_)) return {latest_, true};
      }
      if (now >= deadline && count_ > 0) return {latest_, false};
      if (now >= silent_at)
        throw vergence::app::device_error(
            "no telemetry from the head controller for 1 s: it stopped answering or the link "
            "was lost (check it with `vergence head status`)");
    }
  }
  // The faults reported on axis i (or on the node) since the command started, by name.
  std::string faults_of(std::size_t i, std::uint8_t status) const {
    std::vector<std::string> names;
    {
      std::lock_guard lock{m_};
      for (const auto& r : reports_) {
        if (r.axis != i && r.axis != headlink::kNoAxis) continue;
        auto n = name_of(r.code);
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
      }
    }
    // The status bits, for a fault the node reported before this session (or a lost report).
    namespace af = headlink::axis_fault;
    const auto bits = headlink::status_faults(status);
    const std::pair<std::uint16_t, const char*> known[] = {{af::kLimitSwitch, "limit_switch"},
                                                           {af::kFollowingError, "following_error"},
                                                           {af::kOvercurrent, "overcurrent"},
                                                           {af::kEncoder, "encoder"}};
    for (const auto& [bit, n] : known)
      if ((bits & bit) != 0 && std::find(names.begin(), names.end(), n) == names.end())
        names.emplace_back(n);
    std::string out;
    for (const auto& n : names)
      out += (out.empty() ? "" : ", ") + n;
    return out;
  }

 private:
  link::Client& client_;
  int states_id_ = -1;
  int faults_id_ = -1;
  mutable std::mutex m_;
  std::condition_variable cv_;
  headlink::AxisStates latest_{};
  std::uint64_t count_ = 0;
  std::vector<headlink::FaultReport> reports_;
};

headlink::AxisMode mode_of(const headlink::AxisStates& s, std::size_t i) {
  return headlink::status_mode(s.status[i]);
}
bool homed(const headlink::AxisStates& s, std::size_t i) {
  return (headlink::status_faults(s.status[i]) & headlink::axis_fault::kNotHomed) == 0;
}
bool driving(headlink::AxisMode m) {
  return m == headlink::AxisMode::holding || m == headlink::AxisMode::moving ||
         m == headlink::AxisMode::velocity;
}
std::string axis_name(std::size_t i) {
  return name_of(static_cast<headlink::AxisId>(i));
}
double position_of(const headlink::AxisStates& s, std::size_t i) {
  return headlink::units::from_micro(s.position[i]);
}
template <class F>
void for_axes(std::uint8_t mask, F&& f) {
  for (std::size_t i = 0; i < headlink::kAxisCount; ++i)
    if ((mask & (1U << i)) != 0) f(i);
}

// "pan at 0.500012 (holding, faults: following_error)" — one axis as a sentence part.
std::string axis_report(const MotionWatch& w, const headlink::AxisStates& s, std::size_t i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s at %.6f", axis_name(i).c_str(), position_of(s, i));
  std::string out = std::string{buf} + " (" + name_of(mode_of(s, i));
  if (const auto f = w.faults_of(i, s.status[i]); !f.empty()) out += ", faults: " + f;
  return out + ")";
}

// Sends a motion request; when the node refuses it, says where each axis of `mask` is and
// what its faults are (an axis may fault between the preparation and the request).
template <class F>
auto request_motion(MotionWatch& w, std::uint8_t mask, F&& send) {
  try {
    return send();
  } catch (const link::ClientError& e) {
    if (e.kind() != link::ClientError::Kind::refused) throw;
    auto waited = w.wait(w.count(), transport::SteadyClock::now() + 200ms,
                         [](const headlink::AxisStates&) { return true; });
    headlink::AxisStates& s = waited.first;
    std::string what;
    for_axes(mask, [&](std::size_t i) { what += "\n  " + axis_report(w, s, i); });
    throw vergence::app::device_error(std::string{e.what()} + what);
  }
}

// Clears the watchdog fault the previous command left on the axes of `mask`, then, with
// `enable`, enables those that are off and waits until the node holds them. Every other
// obstacle ends the command with Exit::device and what to do.
void prepare_motion(link::Client& client, MotionWatch& w, std::uint8_t mask,
                    transport::Duration timeout, bool enable = true) {
  using vergence::app::device_error;
  const auto deadline = transport::SteadyClock::now() + std::max<transport::Duration>(timeout, 1s);
  const auto any = [](const headlink::AxisStates&) { return true; };
  auto waited = w.wait(0, deadline, any);
  headlink::AxisStates& s = waited.first;
  bool& got = waited.second;
  if (!got)
    throw device_error("no AxisStates from the head controller within the timeout (--timeout)");
  for_axes(mask, [&](std::size_t i) {
    if (mode_of(s, i) == headlink::AxisMode::absent)
      throw vergence::app::usage_error(axis_name(i) + " is not fitted on this head controller");
  });
  bool faulted = false;
  for_axes(mask,
           [&](std::size_t i) { faulted = faulted || mode_of(s, i) == headlink::AxisMode::fault; });
  if (faulted) {
    clear_faults(client, headlink::FaultCode::watchdog_expired);
    const auto after = w.count();
    std::tie(s, got) = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
      bool clear = true;
      for_axes(mask, [&](std::size_t i) {
        clear = clear && mode_of(now, i) != headlink::AxisMode::fault;
      });
      return clear;
    });
    if (!got) {
      std::string which;
      for_axes(mask, [&](std::size_t i) {
        if (mode_of(s, i) == headlink::AxisMode::fault)
          which += (which.empty() ? "" : "; ") + axis_report(w, s, i);
      });
      throw device_error("a latched fault that a motion command does not clear: " + which +
                         ". Find its cause, then `vergence head faults --clear`");
    }
  }
  if (!enable) return;
  std::uint8_t off = 0;
  std::string unhomed;
  for_axes(mask, [&](std::size_t i) {
    if (driving(mode_of(s, i))) return;
    off = static_cast<std::uint8_t>(off | (1U << i));
    if (!homed(s, i)) unhomed += (unhomed.empty() ? "" : ", ") + axis_name(i);
  });
  if (!unhomed.empty()) throw device_error(unhomed + " not homed: run `vergence head home` first");
  if (off == 0) return;
  client.enable_axes(off, true);
  const auto after = w.count();
  std::tie(s, got) = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
    bool on = true;
    for_axes(off, [&](std::size_t i) { on = on && driving(mode_of(now, i)); });
    return on;
  });
  if (!got) {
    std::string which;
    for_axes(off, [&](std::size_t i) {
      if (!driving(mode_of(s, i))) which += (which.empty() ? "" : "; ") + axis_report(w, s, i);
    });
    throw device_error("the head controller did not enable " + which);
  }
}

// Keeps the session until every axis of `mask` holds within kArrivalToleranceRad of its
// `target` (wire units, µrad), or one stopped short (a fault, a quick stop, a disable, or held
// off its target for kSettleTime), or `timeout` passed. Prints where each axis ended, then
// keeps it `hold_s` more; throws Exit::device naming the faults and where each axis stopped
// when one did not arrive or faulted while held.
void wait_for_arrival(MotionWatch& w, std::uint8_t mask,
                      const std::array<std::int32_t, headlink::kAxisCount>& target,
                      std::uint64_t after, transport::Duration timeout, double hold_s) {
  using vergence::app::device_error;
  const auto deadline = transport::SteadyClock::now() + timeout;
  std::array<std::optional<transport::SteadyClock::time_point>, headlink::kAxisCount> held_off{};
  const auto at_target = [&](const headlink::AxisStates& s, std::size_t i) {
    return mode_of(s, i) == headlink::AxisMode::holding &&
           std::abs(std::int64_t{s.position[i]} - target[i]) <= kArrivalToleranceWire;
  };
  auto waited = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
    bool all = true, stopped = false;
    const auto t = transport::SteadyClock::now();
    for_axes(mask, [&](std::size_t i) {
      const auto m = mode_of(now, i);
      if (at_target(now, i)) return;
      all = false;
      if (m == headlink::AxisMode::holding) {
        if (!held_off[i]) held_off[i] = t;
        stopped = stopped || t - *held_off[i] > kSettleTime;
      } else if (m == headlink::AxisMode::moving) {
        held_off[i].reset();
      } else {
        stopped = true;  // fault, quick stop, disabled
      }
    });
    return all || stopped;
  });
  headlink::AxisStates& s = waited.first;
  bool& got = waited.second;
  bool arrived = true;
  for_axes(mask, [&](std::size_t i) { arrived = arrived && at_target(s, i); });
  if (!arrived) {
    // Let the axes that stop come to rest, for their final positions and fault reports.
    std::tie(s, got) =
        w.wait(w.count(), transport::SteadyClock::now() + 1s, [&](const headlink::AxisStates& now) {
          bool rest = true;
          for_axes(mask, [&](std::size_t i) {
            const auto m = mode_of(now, i);
            rest = rest && m != headlink::AxisMode::moving && m != headlink::AxisMode::quick_stop;
          });
          return rest;
        });
    std::string what;
    for_axes(mask, [&](std::size_t i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s target %.6f: ", axis_name(i).c_str(),
                    headlink::units::from_micro(target[i]));
      what += std::string{"\n  "} + buf + (at_target(s, i) ? "arrived, " : "NOT REACHED, ") +
              axis_report(w, s, i);
    });
    char tolerance[32];
    std::snprintf(tolerance, sizeof tolerance, "%g", kArrivalToleranceRad);
    throw device_error(std::string{"the head did not reach its target (within "} + tolerance +
                       " rad):" + what +
                       "\n  `vergence head faults` shows the latched faults; clear them with "
                       "`--clear` once their cause is gone");
  }
  for_axes(mask, [&](std::size_t i) {
    std::printf("%s at %.6f (target %.6f)\n", axis_name(i).c_str(), position_of(s, i),
                headlink::units::from_micro(target[i]));
  });
  std::fflush(stdout);
  if (hold_s <= 0) return;
  const auto until =
      transport::SteadyClock::now() +
      std::chrono::duration_cast<transport::Duration>(std::chrono::duration<double>{hold_s});
  std::tie(s, got) = w.wait(w.count(), until, [&](const headlink::AxisStates& now) {
    bool lost = false;
    for_axes(mask, [&](std::size_t i) { lost = lost || !driving(mode_of(now, i)); });
    return lost;
  });
  if (got) {
    std::string what;
    for_axes(mask, [&](std::size_t i) { what += "\n  " + axis_report(w, s, i); });
    throw device_error("the head stopped holding during --hold:" + what);
  }
}

constexpr const char* kMotionFooter =
    "The head controller stops every axis 0.1 s after the last heartbeat (its watchdog), so this "
    "command clears a watchdog fault the previous command left, enables the axes it drives, "
    "waits until they have arrived (held within 0.001 rad of the target), prints where each "
    "axis ended, holds them --hold seconds more and exits; the watchdog then stops them. Exit "
    "status 0: every axis arrived; 3: an axis faulted, stopped short or the head controller was "
    "lost (the message names the fault and where each axis stopped); 2: bad usage. Keep one "
    "session (vergence::link::Client, `vergence run`) for continuous control.";

void print_hello(const headlink::Hello& h, const std::string& where) {
  std::printf("head controller node %u on %s\n", h.node_id, where.c_str());
  std::printf("  firmware %u.%u.%u, board %u, headlink %u.%u (schema %08x), boot #%u\n",
              h.firmware_major, h.firmware_minor, h.firmware_patch, h.board_id, h.protocol_major,
              h.protocol_minor, h.schema_hash, h.boot_counter);
}

volatile std::sig_atomic_t g_interrupted = 0;

void setup_head(CLI::App& top) {
  auto* head =
      top.add_subcommand("head", "Inspect, drive, configure and update the head controller");
  head->require_subcommand(1);

  // ---- list -------------------------------------------------------------------------------
  {
    auto* c = head->add_subcommand("list", "Head controllers on CAN interfaces and on USB");
    auto ifaces = std::make_shared<std::vector<std::string>>();
    auto usb = std::make_shared<std::string>();
    c->add_option("--can", *ifaces, "CAN interfaces to probe (default: every CAN interface)");
    c->add_option("--usb", *usb, "USB VID:PID to look for")->default_str("1209:0001");
    c->callback([ifaces, usb] {
      run([&] {
        auto names = ifaces->empty() ? transport::list_can_interfaces() : *ifaces;
        for (const auto& iface : names) {
          auto can = transport::SocketCanTransport::open(iface);
          auto channel = transport::make_can_channel(*can);
          headlink::Hello hello;
          hello.schema_hash = headlink::kSchemaHash;
          hello.node_id = headlink::kHostNodeId;
          channel->send_message(hello, headlink::kNodeBroadcast, 100ms);
          const transport::Deadline deadline{300ms};
          transport::ReceivedMessage m;
          while (!deadline.expired() &&
                 channel->receive(m, deadline.remaining()) == transport::IoStatus::ok) {
            headlink::Hello h{};
            if (m.message_id == static_cast<std::uint8_t>(headlink::MessageId::hello) &&
                headlink::decode(m.payload, h) == headlink::Error::ok)
              std::printf("can:%s node %u firmware %u.%u.%u headlink %u.%u\n", iface.c_str(),
                          h.node_id, h.firmware_major, h.firmware_minor, h.firmware_patch,
                          h.protocol_major, h.protocol_minor);
          }
        }
        for (const auto& d : transport::list_usb_devices(transport::parse_usb_selector(*usb)))
          std::printf("usb:%04x:%04x:%s bus %u address %u \"%s\"\n", d.vendor_id, d.product_id,
                      d.serial.c_str(), d.bus, d.address, d.product.c_str());
      });
    });
  }

  // ---- status -----------------------------------------------------------------------------
  {
    auto* c = head->add_subcommand("status", "Identity, mode, faults and axis states");
    auto o = std::make_shared<LinkOptions>();
    add_link_options(c, *o);
    c->callback([o] {
      run([&] {
        auto s = open_session(*o);
        print_hello(s->client->node_hello(), s->connection.transport->name());
        const auto wait = std::chrono::duration_cast<transport::Duration>(
            std::chrono::duration<double>{o->timeout_s});
        if (auto st = first<headlink::NodeStatus>(*s->client, wait)) {
          std::printf("  mode %s, health %s, faults: %s\n", name_of(st->mode).c_str(),
                      name_of(st->health).c_str(), fault_list(st->active_faults).c_str());
          std::printf("  supply %.2f V, temperature %.1f °C, up %u s\n", st->supply_mv / 1000.0,
                      st->temperature_cdeg / 100.0, st->uptime_s);
        } else {
          std::printf("  no NodeStatus within %.1f s\n", o->timeout_s);
        }
        if (auto a = first<headlink::AxisStates>(*s->client, wait)) {
          for (std::size_t i = 0; i < headlink::kAxisCount; ++i) {
            const auto mode = headlink::status_mode(a->status[i]);
            if (mode == headlink::AxisMode::absent) continue;
            std::printf("  %-15s %-10s %12.6f %10.3f\n",
                        name_of(static_cast<headlink::AxisId>(i)).c_str(), name_of(mode).c_str(),
                        headlink::units::from_micro(a->position[i]),
                        headlink::units::from_milli(a->velocity[i]));
          }
        }
        const auto sync = s->client->clock_sync();
        if (sync.valid())
          std::printf("  clock: node - host = %.0f µs, drift %.1f ppm, delay %.0f µs\n",
                      sync.offset_us(static_cast<double>(transport::steady_us())), sync.drift_ppm(),
                      sync.last_delay_us());
      });
    });
  }

  // ---- monitor ----------------------------------------------------------------------------
  {
    auto* c = head->add_subcommand(
        "monitor",
        "Live axes, modes, faults and link statistics. A node that sends nothing for 0.5 s "
        "(the host's node-offline time) is shown as LINK LOST (--json: an object "
        "{\"event\": \"link_lost\", ...}); when nothing arrives for --timeout seconds (at least "
        "0.5), monitor exits 3");
    auto o = std::make_shared<LinkOptions>();
    auto json = std::make_shared<bool>(false);
    auto duration = std::make_shared<double>(0);
    add_link_options(c, *o);
    c->add_flag("--json", *json, "one JSON object per message on stdout");
    c->add_option("--duration", *duration, "stop after this many seconds (0: until Ctrl-C)")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    c->callback([o, json, duration] {
      run([&] {
        auto s = open_session(*o);
        std::mutex out;
        headlink::AxisStates latest{};
        headlink::NodeStatus status{};
        // The arrival of the node's latest telemetry: the link is lost when it is too old.
        auto last_rx = transport::SteadyClock::now();
        const auto emit = [&](std::uint8_t id, const auto& msg, const link::TelemetryMeta& meta) {
          std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
          const auto enc = headlink::encode(msg, buf);
          auto j = link::message_json(id, {buf.data(), enc.value});
          j["host_time_s"] =
              std::chrono::duration<double>(meta.host_time.time_since_epoch()).count();
          if (meta.lost_before != 0) j["lost_before"] = meta.lost_before;
          std::lock_guard lock{out};
          std::cout << j.dump() << "\n" << std::flush;
        };
        s->client->subscribe<headlink::AxisStates>(
            [&](const headlink::AxisStates& m, const link::TelemetryMeta& meta) {
              if (*json) emit(static_cast<std::uint8_t>(m.kInfo.id), m, meta);
              std::lock_guard lock{out};
              latest = m;
              last_rx = transport::SteadyClock::now();
            });
        s->client->subscribe<headlink::NodeStatus>(
            [&](const headlink::NodeStatus& m, const link::TelemetryMeta& meta) {
              if (*json) emit(static_cast<std::uint8_t>(m.kInfo.id), m, meta);
              std::lock_guard lock{out};
              status = m;
              last_rx = transport::SteadyClock::now();
            });
        s->client->subscribe<headlink::FaultReport>(
            [&](const headlink::FaultReport& m, const link::TelemetryMeta& meta) {
              if (*json) emit(static_cast<std::uint8_t>(m.kInfo.id), m, meta);
            });
        std::signal(SIGINT, [](int) { g_interrupted = 1; });
        const auto end =
            transport::SteadyClock::now() + std::chrono::duration_cast<transport::Duration>(
                                                std::chrono::duration<double>{*duration});
        // Lost after the host's node-offline time without telemetry (the node streams axis
        // states at 200 Hz and its status at 10 Hz); given up after --timeout (at least that).
        const auto lost_after = std::chrono::microseconds{headlink::kNodeOfflineAfterUs};
        const auto give_up_after = std::max<transport::Duration>(
            lost_after, std::chrono::duration_cast<transport::Duration>(
                            std::chrono::duration<double>{o->timeout_s}));
        const std::string where = s->connection.transport->name();
        bool lost = false;
        while (g_interrupted == 0 && (*duration <= 0 || transport::SteadyClock::now() < end)) {
          // The refresh period of a table a person reads, and of the link's check.
          std::this_thread::sleep_for(*json ? 50ms : 200ms);
          std::lock_guard lock{out};
          const double silent_s =
              std::chrono::duration<double>(transport::SteadyClock::now() - last_rx).count();
          const bool now_lost = transport::SteadyClock::now() - last_rx > lost_after;
          if (*json && now_lost != lost) {
            nlohmann::json j;
            j["event"] = now_lost ? "link_lost" : "link_restored";
            j["node"] = o->node;
            j["link"] = where;
            if (now_lost) j["silent_s"] = silent_s;
            j["host_time_s"] =
                std::chrono::duration<double>(transport::SteadyClock::now().time_since_epoch())
                    .count();
            std::cout << j.dump() << "\n" << std::flush;
          }
          lost = now_lost;
          if (lost && transport::SteadyClock::now() - last_rx > give_up_after) {
            char text[64];
            std::snprintf(text, sizeof text, "%.1f", silent_s);
            throw vergence::app::device_error(
                "lost the head controller node " + std::to_string(o->node) + " on " + where +
                ": no telemetry for " + text +
                " s (is it powered, its cable or the emulator still there?)");
          }
          if (*json) continue;
          const auto stats = s->client->stream_stats(headlink::MessageId::axis_states);
          const auto link_stats = s->connection.transport->stats();
          std::printf("\033[H\033[2J");
          if (lost)
            std::printf(
                "LINK LOST: no telemetry for %.1f s from node %u on %s; last known values "
                "below (monitor exits 3 after %.1f s without telemetry)\n",
                silent_s, o->node, where.c_str(),
                std::chrono::duration<double>(give_up_after).count());
          std::printf("node %u  mode %s  health %s  faults: %s\n", o->node,
                      name_of(status.mode).c_str(), name_of(status.health).c_str(),
                      fault_list(status.active_faults).c_str());
          std::printf("%-15s %-10s %14s %12s %6s\n", "axis", "mode", "position", "velocity",
                      "effort");
          for (std::size_t i = 0; i < headlink::kAxisCount; ++i)
            std::printf("%-15s %-10s %14.6f %12.3f %5d%%\n",
                        name_of(static_cast<headlink::AxisId>(i)).c_str(),
                        name_of(headlink::status_mode(latest.status[i])).c_str(),
                        headlink::units::from_micro(latest.position[i]),
                        headlink::units::from_milli(latest.velocity[i]), latest.effort_pct[i]);
          std::printf(
              "axis states: %llu received, %llu lost in %llu gaps; link: %llu frames/%llu bytes "
              "in, "
              "%llu error frames, %llu bus-off\n",
              static_cast<unsigned long long>(stats.received),
              static_cast<unsigned long long>(stats.lost),
              static_cast<unsigned long long>(stats.gaps),
              static_cast<unsigned long long>(link_stats.frames_received),
              static_cast<unsigned long long>(link_stats.bytes_received),
              static_cast<unsigned long long>(link_stats.error_frames),
              static_cast<unsigned long long>(link_stats.bus_off_count));
          std::fflush(stdout);
        }
      });
    });
  }

  // ---- move / saccade / home / stop -------------------------------------------------------
  {
    auto* c = head->add_subcommand("move", "Move one axis to a position (rad, or m for drive)");
    auto o = std::make_shared<LinkOptions>();
    auto axis = std::make_shared<std::string>();
    auto target = std::make_shared<double>(0);
    auto velocity = std::make_shared<double>(0);
    auto accel = std::make_shared<double>(0);
    add_link_options(c, *o);
    c->add_option("axis", *axis, "pan, elevation, vergence_left, vergence_right, steering, drive")
        ->required();
    c->add_option("target", *target, "target position (rad; m for drive)")
        ->required()
        ->check(vergence::app::finite_number())
        ->allow_extra_args(false);
    c->add_option("--velocity", *velocity, "profile velocity limit (rad/s; 0 = axis default)")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    c->add_option("--acceleration", *accel, "profile acceleration limit (rad/s²; 0 = default)")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    auto hold = std::make_shared<double>(0);
    c->add_option("--hold", *hold, "seconds to hold the target after arriving")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    c->footer(kMotionFooter);
    c->callback([=] {
      run([&] {
        const auto a = axis_or_throw(*axis);
        const auto i = static_cast<std::size_t>(a);
        std::array<std::int32_t, headlink::kAxisCount> t{};
        t[i] = micro(*target);
        const auto v = micro(*velocity);
        const auto acc = micro(*accel);
        auto s = open_session(*o);
        MotionWatch w{*s->client};
        const auto timeout = std::chrono::duration_cast<transport::Duration>(
            std::chrono::duration<double>{o->timeout_s});
        prepare_motion(*s->client, w, headlink::axis_bit(a), timeout);
        const auto after = w.count();
        request_motion(w, headlink::axis_bit(a), [&] { s->client->move_axis(a, t[i], v, acc); });
        std::printf("%s moving to %.6f\n", axis->c_str(), *target);
        std::fflush(stdout);
        wait_for_arrival(w, headlink::axis_bit(a), t, after, 30s, *hold);
      });
    });
  }
  {
    auto* c = head->add_subcommand("saccade", "Synchronised move of the head axes (rad)");
    auto o = std::make_shared<LinkOptions>();
    auto targets = std::make_shared<std::array<std::optional<double>, 4>>();
    add_link_options(c, *o);
    const std::array<const char*, 4> names{"--pan", "--elevation", "--vergence-left",
                                           "--vergence-right"};
    for (std::size_t i = 0; i < 4; ++i)
      c->add_option_function<double>(
           names[i], [targets, i](double v) { (*targets)[i] = v; }, "target (rad)")
          ->check(vergence::app::finite_number());
    auto hold = std::make_shared<double>(0);
    c->add_option("--hold", *hold, "seconds to hold the targets after arriving")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    c->footer(kMotionFooter);
    c->callback([=] {
      run([&] {
        std::array<std::int32_t, headlink::kHeadAxisCount> t{};
        std::array<std::int32_t, headlink::kAxisCount> all{};
        std::uint8_t mask = 0;
        for (std::size_t i = 0; i < 4; ++i)
          if ((*targets)[i]) {
            t[i] = all[i] = micro(*(*targets)[i]);
            mask = static_cast<std::uint8_t>(mask | (1U << i));
          }
        if (mask == 0)
          throw vergence::app::usage_error(
              "give at least one target: --pan, --elevation, --vergence-left, --vergence-right");
        auto s = open_session(*o);
        MotionWatch w{*s->client};
        prepare_motion(*s->client, w, mask,
                       std::chrono::duration_cast<transport::Duration>(
                           std::chrono::duration<double>{o->timeout_s}));
        const auto after = w.count();
        const auto plan = request_motion(w, mask, [&] { return s->client->saccade(mask, t); });
        std::printf("saccade planned: %.1f ms (starts at node time %u µs)\n",
                    plan.duration_us / 1000.0, plan.start_us);
        std::fflush(stdout);
        wait_for_arrival(w, mask, all, after, std::chrono::microseconds{plan.duration_us} + 2s,
                         *hold);
      });
    });
  }
  for (const bool enable : {true, false}) {
    auto* c = head->add_subcommand(
        enable ? "enable" : "disable",
        enable ? "Switch the drives of axes on (default: every fitted axis); they hold position "
                 "for --hold seconds, then the watchdog stops them"
               : "Switch the drives of axes off (default: every axis); they coast");
    auto o = std::make_shared<LinkOptions>();
    auto axes = std::make_shared<std::vector<std::string>>();
    auto hold = std::make_shared<double>(0);
    add_link_options(c, *o);
    if (enable) {
      c->add_option("--hold", *hold, "seconds to keep the session (and the axes enabled)")
          ->capture_default_str()
          ->check(vergence::app::non_negative_number());
      c->footer(kMotionFooter);
    }
    c->add_option("axes", *axes, "axes (pan, elevation, vergence_left, vergence_right, ...)");
    c->callback([=] {
      run([&] {
        std::uint8_t mask = mask_of(*axes, headlink::kAllAxes);
        auto s = open_session(*o);
        if (axes->empty()) {
          // Every axis the node has (naming an absent one is refused as bad_axis).
          const auto wait = std::chrono::duration_cast<transport::Duration>(
              std::chrono::duration<double>{o->timeout_s});
          if (auto a = first<headlink::AxisStates>(*s->client, wait)) {
            mask = 0;
            for (std::size_t i = 0; i < headlink::kAxisCount; ++i) {
              if (headlink::status_mode(a->status[i]) != headlink::AxisMode::absent)
                mask = static_cast<std::uint8_t>(
                    mask | headlink::axis_bit(static_cast<headlink::AxisId>(i)));
            }
          }
        }
        if (enable) {
          MotionWatch w{*s->client};
          prepare_motion(*s->client, w, mask,
                         std::chrono::duration_cast<transport::Duration>(
                             std::chrono::duration<double>{o->timeout_s}));
        } else {
          s->client->enable_axes(mask, false);
        }
        std::printf("%s\n", enable ? "enabled" : "disabled");
        std::fflush(stdout);
        if (*hold > 0)
          std::this_thread::sleep_for(std::chrono::duration_cast<transport::Duration>(
              std::chrono::duration<double>{*hold}));
      });
    });
  }
  {
    auto* c = head->add_subcommand(
        "home", "Run the homing sequence of idle or holding axes (default: the head axes)");
    c->footer(
        "Clears a watchdog fault the previous command left, then homes the axes as they are: "
        "idle ones (the firmware homes only an idle or a holding axis, and an axis that homes on "
        "its index cannot be enabled before) end homed and idle, holding ones home from where "
        "they hold and hold again. Waits until every axis has homed and prints where each "
        "ended. Exit status 0: all homed; 3: the search faulted or did not finish (the message "
        "names the fault and where each axis stopped), or the head controller was lost; 2: bad "
        "usage.");
    auto o = std::make_shared<LinkOptions>();
    auto axes = std::make_shared<std::vector<std::string>>();
    add_link_options(c, *o);
    c->add_option("axes", *axes, "axes to home");
    c->callback([=] {
      run([&] {
        const auto mask = mask_of(*axes, headlink::kHeadAxes);
        auto s = open_session(*o);
        MotionWatch w{*s->client};
        prepare_motion(*s->client, w, mask,
                       std::chrono::duration_cast<transport::Duration>(
                           std::chrono::duration<double>{o->timeout_s}),
                       false);
        const auto after = w.count();
        request_motion(w, mask, [&] { s->client->home_axes(mask); });
        std::printf("homing started\n");
        std::fflush(stdout);
        // Done when no axis searches any more and each is homed; an axis still idle and not
        // homed a while after the request never started.
        const auto started = transport::SteadyClock::now();
        const auto finished = [&](const headlink::AxisStates& now) {
          bool done = true, stopped = false;
          for_axes(mask, [&](std::size_t i) {
            const auto m = mode_of(now, i);
            if (m == headlink::AxisMode::homing) {
              done = false;
            } else if (m == headlink::AxisMode::fault || m == headlink::AxisMode::quick_stop) {
              stopped = true;
            } else if (!homed(now, i)) {
              done = false;
              stopped = stopped || transport::SteadyClock::now() - started > kSettleTime;
            }
          });
          return done || stopped;
        };
        // The first AxisStates after the request may predate it: judge from the second on.
        auto waited = w.wait(after + 1, started + 60s, finished);
        headlink::AxisStates& st = waited.first;
        bool& got = waited.second;
        bool ok = got;
        for_axes(mask, [&](std::size_t i) {
          const auto m = mode_of(st, i);
          ok = ok && homed(st, i) && (m == headlink::AxisMode::disabled || driving(m));
        });
        if (!ok) {
          std::string what;
          for_axes(mask, [&](std::size_t i) {
            what += std::string{"\n  "} + (homed(st, i) ? "homed, " : "NOT HOMED, ") +
                    axis_report(w, st, i);
          });
          throw vergence::app::device_error(
              std::string{got ? "homing failed:" : "homing did not finish within 60 s:"} + what +
              "\n  `vergence head faults` shows the latched faults; clear them with `--clear` "
              "once their cause is gone, then home again");
        }
        for_axes(mask, [&](std::size_t i) {
          std::printf("%s homed, at %.6f (%s)\n", axis_name(i).c_str(), position_of(st, i),
                      name_of(mode_of(st, i)).c_str());
        });
      });
    });
  }
  {
    auto* c = head->add_subcommand("stop", "Quick-stop every axis (or the ones named)");
    c->footer(
        "Brakes every moving axis at its quick-stop deceleration, waits until they are at rest "
        "and prints where each stopped (and the faults of any axis a fault stopped). Exit status "
        "0: every axis at rest; 3: one did not come to rest or the head controller did not "
        "answer; 2: bad usage.");
    auto o = std::make_shared<LinkOptions>();
    auto axes = std::make_shared<std::vector<std::string>>();
    add_link_options(c, *o);
    c->add_option("axes", *axes, "axes to stop (default: all)");
    c->callback([=] {
      run([&] {
        auto mask = mask_of(*axes, headlink::kAllAxes);
        auto s = open_session(*o);
        MotionWatch w{*s->client};
        const auto after = w.count();
        s->client->quick_stop(mask);
        const auto at_rest = [&](const headlink::AxisStates& now) {
          bool rest = true;
          for_axes(mask, [&](std::size_t i) {
            const auto m = mode_of(now, i);
            rest = rest && m != headlink::AxisMode::moving && m != headlink::AxisMode::velocity &&
                   m != headlink::AxisMode::quick_stop;
          });
          return rest;
        };
        // A quick stop holds once at rest: judge from the second AxisStates on.
        auto waited = w.wait(after + 1, transport::SteadyClock::now() + 10s, at_rest);
        headlink::AxisStates& st = waited.first;
        bool& got = waited.second;
        // An axis in fault is at rest too (its bridge is off): stopping was done, and the
        // report names its faults.
        std::string report;
        for_axes(mask, [&](std::size_t i) {
          if (mode_of(st, i) != headlink::AxisMode::absent)
            report += "\n  " + axis_report(w, st, i);
        });
        if (!got) throw vergence::app::device_error("the axes did not come to rest:" + report);
        std::printf("stopped:%s\n", report.c_str());
      });
    });
  }

  // ---- params -----------------------------------------------------------------------------
  {
    auto* p = head->add_subcommand("params", "Read, write, save, dump and load parameters");
    p->require_subcommand(1);
    auto o = std::make_shared<LinkOptions>();
    {
      auto* c = p->add_subcommand("get", "Print one parameter");
      auto id = std::make_shared<int>(0);
      add_link_options(c, *o);
      c->add_option("id", *id, "parameter name (pan.max_velocity_rad_s) or id")
          ->required()
          ->transform(param_id_or_name());
      c->callback([=] {
        run([&] {
          auto s = open_session(*o);
          const auto v = s->client->param_get(static_cast<std::uint16_t>(*id));
          print_param(*id, v);
        });
      });
    }
    {
      auto* c = p->add_subcommand("set", "Set one parameter (in RAM; `params save` persists)");
      auto id = std::make_shared<int>(0);
      auto value = std::make_shared<std::string>();
      add_link_options(c, *o);
      c->add_option("id", *id, "parameter name (pan.max_velocity_rad_s) or id")
          ->required()
          ->transform(param_id_or_name());
      c->add_option("value", *value, "new value (its type is the parameter's)")->required();
      c->callback([=] {
        run([&] {
          auto s = open_session(*o);
          const auto pid = static_cast<std::uint16_t>(*id);
          const auto current = s->client->param_get(pid);
          std::uint32_t raw = 0;
          try {
            raw = link::parse_param_value(current.type, *value);
          } catch (const std::invalid_argument& e) {
            throw vergence::app::device_error("parameter " + link::param_label(pid) + ": " +
                                              e.what());
          }
          print_param(*id, s->client->param_set(pid, current.type, raw));
        });
      });
    }
    {
      auto* c = p->add_subcommand("save", "Persist every parameter to the head controller's flash");
      add_link_options(c, *o);
      c->callback([=] {
        run([&] {
          open_session(*o)->client->param_save();
          std::printf("saved\n");
        });
      });
    }
    {
      auto* c = p->add_subcommand("dump", "Write every parameter as YAML (stdout or a file)");
      auto file = std::make_shared<std::string>();
      auto max_id = std::make_shared<int>(-1);
      add_link_options(c, *o);
      c->add_option("file", *file, "output file (default: stdout)");
      c->add_option("--max-id", *max_id,
                    "read every id from 0 to this one (default: the node's and every axis' "
                    "parameters, as docs/firmware.md lays them out)")
          ->check(unsigned_integer(0, 65534));
      c->callback([=] {
        run([&] {
          auto s = open_session(*o);
          const auto params =
              *max_id < 0 ? link::read_all_params(*s->client)
                          : link::read_all_params(*s->client, static_cast<std::uint16_t>(*max_id));
          const auto yaml = link::params_to_yaml(params, s->client->node_hello());
          if (file->empty()) {
            std::cout << yaml;
          } else {
            std::ofstream out{*file};
            if (!(out << yaml)) throw CommandError{"cannot write " + *file};
          }
        });
      });
    }
    {
      auto* c =
          p->add_subcommand("load", "Validate a YAML parameter file, then set every parameter");
      auto file = std::make_shared<std::string>();
      add_link_options(c, *o);
      c->add_option("file", *file, "parameter file (from `params dump`)")->required();
      c->callback([=] {
        run([&] {
          std::ifstream in{*file};
          if (!in) throw vergence::app::usage_error("cannot read " + *file);
          std::stringstream text;
          text << in.rdbuf();
          link::ParamSet params;
          try {
            params = link::params_from_yaml(text.str(), *file);
          } catch (const std::runtime_error& e) {
            throw vergence::app::usage_error(e.what());
          }
          auto s = open_session(*o);
          const auto refusals = link::write_params(*s->client, params);
          for (const auto& r : refusals)
            std::fprintf(stderr, "%s\n", r.c_str());
          if (!refusals.empty())
            throw vergence::app::device_error(std::to_string(refusals.size()) + " of " +
                                              std::to_string(params.size()) +
                                              " parameters were refused");
          std::printf("%zu parameters set (run `vergence head params save` to keep them)\n",
                      params.size());
        });
      });
    }
  }

  // ---- faults -----------------------------------------------------------------------------
  {
    auto* c = head->add_subcommand("faults", "Active faults (and --clear the latched ones)");
    auto o = std::make_shared<LinkOptions>();
    auto clear = std::make_shared<bool>(false);
    add_link_options(c, *o);
    c->add_flag("--clear", *clear, "clear latched faults whose cause is gone");
    c->callback([=] {
      run([&] {
        auto s = open_session(*o);
        if (*clear) {
          clear_faults(*s->client);
          std::printf("faults cleared\n");
        }
        const auto wait = std::chrono::duration_cast<transport::Duration>(
            std::chrono::duration<double>{o->timeout_s});
        if (auto st = first<headlink::NodeStatus>(*s->client, wait))
          std::printf("active faults: %s\n", fault_list(st->active_faults).c_str());
        else
          throw vergence::app::device_error(
              "no NodeStatus from the head controller within the timeout");
      });
    });
  }

  // ---- flash ------------------------------------------------------------------------------
  {
    auto* c = head->add_subcommand(
        "flash",
        "Update the head controller's firmware through its bootloader (image from the firmware "
        "build: build/firmware/head-controller.bin)");
    c->footer(
        "The image is checked before anything is sent; the controller reboots into its "
        "bootloader, the image is erased, written in 128-byte chunks and verified (CRC-32 and "
        "SHA-256) there, and the controller reboots into it. Its version must then be the "
        "image's. Parameters are read before and restored if the new firmware lost any. An "
        "interrupted update (Ctrl-C, a lost link) leaves the controller in its bootloader; the "
        "same command resumes it. docs/flashing.md has the other ways (SWD, ROM DFU).");
    auto o = std::make_shared<LinkOptions>();
    auto file = std::make_shared<std::string>();
    auto no_resume = std::make_shared<bool>(false);
    auto no_params = std::make_shared<bool>(false);
    auto quiet = std::make_shared<bool>(false);
    add_link_options(c, *o);
    c->add_option("file", *file, "image file (.bin with its image header)")->required();
    c->add_flag("--restart", *no_resume,
                "write the whole image even if a partial one could resume");
    c->add_flag("--no-keep-params", *no_params,
                "do not read the parameters before nor restore them after");
    c->add_flag("--quiet", *quiet, "no progress bar");
    c->callback([=] {
      run([&] {
        link::FirmwareImage img;
        try {
          img = link::load_firmware_image(*file);
        } catch (const link::UpdateError& e) {
          // Nothing was sent: the application runs on.
          throw vergence::app::usage_error(std::string{e.what()} +
                                           "; nothing was sent to the head controller");
        }
        std::printf("image: %.*s %s, %zu bytes, board %u\n",
                    static_cast<int>(strnlen(img.header.name.data(), img.header.name.size())),
                    img.header.name.data(), link::version_string(img.header.version).c_str(),
                    img.bytes.size(), img.header.board_id);
        std::fflush(stdout);
        auto s = open_session(*o);
        link::UpdateOptions options;
        // Each step's first wait is short (a lost frame is asked again soon, the wait growing
        // each time: docs/flashing.md); --timeout bounds it.
        options.reply_timeout =
            std::min<transport::Duration>(std::chrono::duration_cast<transport::Duration>(
                                              std::chrono::duration<double>{o->timeout_s}),
                                          std::chrono::milliseconds{250});
        options.resume = !*no_resume;
        options.keep_params = !*no_params;
        g_interrupted = 0;
        std::signal(SIGINT, [](int) { g_interrupted = 1; });
        options.cancelled = [] { return g_interrupted != 0; };
        auto& console = vergence::app::Console::err();
        const bool tty = console.terminal();
        const auto start = std::chrono::steady_clock::now();
        int last_percent = -1;
        auto last_phase = link::UpdateProgress::Phase::entering;
        options.progress = [&](const link::UpdateProgress& p) {
          if (*quiet) return;
          const int percent =
              p.bytes_total == 0 ? 0 : static_cast<int>(100 * p.bytes_done / p.bytes_total);
          if (percent == last_percent && p.phase == last_phase) return;
          // On a terminal one line redrawn; in a log a line per phase and per 10 %.
          if (!tty && p.phase == last_phase && percent / 10 == last_percent / 10) return;
          last_percent = percent;
          last_phase = p.phase;
          constexpr int kWidth = 30;
          const int filled = percent * kWidth / 100;
          char line[160];
          std::snprintf(line, sizeof line, "flash: %-24s [%.*s%*s] %3d%%  %zu/%zu bytes",
                        link::to_string(p.phase), filled, "##############################",
                        kWidth - filled, "", percent, p.bytes_done, p.bytes_total);
          console.status(line);
        };
        link::UpdateResult r;
        try {
          r = link::update_firmware(*s->client, img, options);
        } catch (const link::UpdateInterrupted& e) {
          console.end_status();
          throw CommandError{e.what(), vergence::app::code(vergence::app::Exit::interrupted)};
        } catch (const link::UpdateError& e) {
          console.end_status();
          throw vergence::app::device_error(e.what());
        } catch (const link::ClientError& e) {
          console.end_status();
          throw vergence::app::device_error(
              std::string{e.what()} +
              "; if the update had started, the head controller waits in its "
              "bootloader: run the same `vergence head flash` again");
        }
        console.end_status();
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf(
            "flashed %s (was %s): %zu bytes sent in %.1f s%s\n",
            link::version_string(r.after).c_str(),
            r.was_in_bootloader ? "in its bootloader" : link::version_string(r.before).c_str(),
            r.bytes_sent, secs,
            r.resumed_at != 0 ? (", resumed at byte " + std::to_string(r.resumed_at)).c_str() : "");
        if (r.params_checked != 0) {
          std::printf("parameters: %zu checked, %zu restored\n", r.params_checked,
                      r.params_restored);
        } else if (!*no_params) {
          std::printf("parameters: not checked (no application was running before)\n");
        }
      });
    });
  }

  // ---- reset (GPIO) -----------------------------------------------------------------------
  {
    auto* c = head->add_subcommand(
        "reset",
        "Reset the head controller through its NRST line (GPIO), optionally into the "
        "MCU's ROM (USB DFU) bootloader through BOOT0, for recovery");
    c->footer(
        "The lines come from a YAML file with a gpio: section (head_reset, and head_boot0 for "
        "--rom-bootloader), as host/gpio/lines.hpp describes. With --rom-bootloader, BOOT0 is "
        "held active through the reset (the MCU samples it as reset ends) and the controller "
        "then enumerates as an STM32 DFU device (dfu-util, docs/flashing.md); the command "
        "releases the lines when it exits, so the next reset starts the application again.");
    auto file = std::make_shared<std::string>();
    auto rom = std::make_shared<bool>(false);
    c->add_option("--gpio", *file, "the GPIO lines file")->required();
    c->add_flag("--rom-bootloader", *rom, "hold BOOT0 active across the reset");
    c->callback([=] {
      vergence::gpio::GpioConfig gpio;
      try {
        gpio = vergence::gpio::load_gpio_config(*file);
        if (!gpio.head_reset) throw CommandError{*file + ": gpio: has no head_reset line", 2};
        if (*rom && !gpio.head_boot0)
          throw CommandError{*file + ": gpio: has no head_boot0 line (needed by --rom-bootloader)",
                             2};
        vergence::gpio::HeadRecovery recovery{*gpio.head_reset, gpio.head_boot0, gpio.reset_hold};
        if (*rom) {
          recovery.reset_to_rom_bootloader();
          std::this_thread::sleep_for(gpio.reset_hold);  // BOOT0 sampled well after NRST rises
          std::printf("reset into the ROM bootloader\n");
        } else {
          recovery.reset_to_application();
          std::printf("reset into the application\n");
        }
      } catch (const vergence::gpio::GpioError& e) {
        throw CommandError{e.what()};
      }
    });
  }

  // ---- decode -----------------------------------------------------------------------------
  {
    auto* c =
        head->add_subcommand("decode", "Turn a `candump -L` log or a stream capture into messages");
    auto file = std::make_shared<std::string>();
    auto stream = std::make_shared<bool>(false);
    auto json = std::make_shared<bool>(false);
    c->add_option("file", *file, "capture file ('-' for stdin)")->required();
    c->add_flag("--stream", *stream,
                "the file is a raw headlink byte stream (USB/serial), not candump");
    c->add_flag("--json", *json, "one JSON object per message");
    c->callback([=] {
      std::ifstream f;
      std::istream* in = &std::cin;
      if (*file != "-") {
        f.open(*file, std::ios::binary);
        if (!f) throw vergence::app::usage_error("cannot read " + *file);
        in = &f;
      }
      const auto sink = [&](const link::DecodedMessage& m) {
        if (*json) {
          auto j = link::message_json(m.message_id, m.payload);
          j["source"] = m.source;
          j["destination"] = m.destination;
          if (!*stream) j["time_s"] = m.time_s;
          std::cout << j.dump() << "\n";
        } else {
          if (!*stream) std::printf("(%.6f) ", m.time_s);
          std::printf("%u->%u %s\n", m.source, m.destination,
                      link::describe_message(m.message_id, m.payload).c_str());
        }
      };
      const auto summary =
          *stream ? link::decode_stream_capture(*in, sink) : link::decode_candump_log(*in, sink);
      std::fprintf(stderr, "decode: %zu messages from %zu %s, %llu framing errors",
                   summary.messages, summary.frames, *stream ? "bytes" : "frames",
                   static_cast<unsigned long long>(summary.errors.errors()));
      if (summary.bad_lines != 0)
        std::fprintf(stderr, ", %zu unreadable lines (first: %s)", summary.bad_lines,
                     summary.first_bad_line.c_str());
      std::fprintf(stderr, "\n");
      if (summary.bad_lines != 0 && summary.messages == 0)
        throw vergence::app::usage_error(*file +
                                         " is not a `candump -L` log: " + summary.first_bad_line);
    });
  }
}

vergence::app::CommandRegistration reg{"head", setup_head};

}  // namespace
