// `vergence head ...` — the head controller from the command line. Every command talks over
// `--can IFACE`, `--usb [VID:PID[:SERIAL]]` or `--serial DEV`; the logic is in vergence::link.
#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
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
#include "vergence/app/live_option.hpp"
#include "vergence/common/nearest_names.hpp"
#include "vergence/gpio/lines.hpp"
#include "vergence/link/client.hpp"
#include "vergence/link/decode.hpp"
#include "vergence/link/discover.hpp"
#include "vergence/link/motion.hpp"
#include "vergence/link/params.hpp"
#include "vergence/link/updater.hpp"
#include "vergence/live/live_sink.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/recorder.hpp"
#include "vergence/record/stream_reader.hpp"
#include "vergence/robot/headlink_frames.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/transport/connection.hpp"
#include "vergence/transport/error.hpp"
#include "vergence/transport/socketcan.hpp"
#include "vergence/transport/usb.hpp"

namespace {

using namespace std::chrono_literals;
using vergence::app::CommandError;
namespace link = vergence::link;
namespace transport = vergence::transport;
using link::axis_name;
using link::axis_report;
using link::clear_faults;
using link::driving;
using link::enum_name;
using link::first;
using link::for_axes;
using link::homed;
using link::mode_of;
using link::MotionWatch;
using link::position_of;
using link::prepare_motion;
using link::request_motion;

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
    if (e.kind() == link::ClientError::Kind::not_fitted) throw vergence::app::usage_error(e.what());
    throw vergence::app::device_error(e.what());
  } catch (const transport::LinkError& e) {
    throw vergence::app::device_error(e.what());
  }
}

headlink::AxisId axis_or_throw(const std::string& name) {
  if (auto a = link::axis_of(name)) return *a;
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
        return "unknown parameter '" + text + "' (" + vergence::common::nearest_names(text, names) +
               "; `vergence head params dump` lists every one)";
      },
      "NAME|ID"};
}

void print_param(int id, const headlink::ParamValue& v) {
  std::printf("%s\n", link::describe_param(static_cast<std::uint16_t>(id), v).c_str());
}

// Waits for the motion's arrival (link::wait_for_arrival), prints where each axis ended, then
// holds the axes `hold_s` more (link::hold_axes).
void arrive_and_hold(link::MotionWatch& w, std::uint8_t mask,
                     const std::array<std::int32_t, headlink::kAxisCount>& target,
                     std::uint64_t after, transport::Duration timeout, double hold_s) {
  const headlink::AxisStates s = link::wait_for_arrival(w, mask, target, after, timeout);
  link::for_axes(mask, [&](std::size_t i) {
    std::printf("%s at %.6f (target %.6f)\n", link::axis_name(i).c_str(), link::position_of(s, i),
                headlink::units::from_micro(target[i]));
  });
  std::fflush(stdout);
  link::hold_axes(w, mask, hold_s);
}

constexpr const char* kMotionFooter =
    "The head controller stops every axis 0.1 s after the last heartbeat (its watchdog), so this "
    "command clears a watchdog fault the previous command left, enables the axes it drives, "
    "waits until they have arrived (held within 0.001 rad of the target), prints where each "
    "axis ended, holds them --hold seconds more and exits; the watchdog then stops them. Exit "
    "status 0: every axis arrived; 3: an axis faulted, stopped short or the head controller was "
    "lost (the message names the fault and where each axis stopped); 2: bad usage. Keep one "
    "session (vergence::link::Client, `vergence run`) for continuous control.";

volatile std::sig_atomic_t g_interrupted = 0;

std::string hash_text(std::uint32_t hash) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", hash);
  return text;
}

// `head monitor --record FILE`: the recorder, created now (a file that cannot be written is
// refused before the link is opened), on a queue of its own; the frames channel's metadata
// (the catalogue, the protocol version, the link) given before its first frame.
std::shared_ptr<vergence::record::Recorder> open_monitor_recording(const std::string& file,
                                                                   vergence::topics::Bus& bus) {
  std::shared_ptr<vergence::record::Recorder> recorder;
  try {
    const std::filesystem::path path{file};
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    recorder = std::make_shared<vergence::record::Recorder>(path);
  } catch (const std::exception& e) {
    throw vergence::app::usage_error(std::string{"--record: "} + e.what());
  }
  bus.attach_queued(recorder, 4096);
  return recorder;
}

// Ends the recording (what is queued written, the summary and footer) and says what it holds;
// a recording that could not be completed fails the command (exit 1).
void close_monitor_recording(vergence::record::Recorder& recorder, vergence::topics::Bus& bus) {
  bus.close();
  for (const auto& st : bus.stats()) {
    if (st.dropped != 0)
      std::fprintf(stderr,
                   "monitor: the recording dropped %llu messages: the disk could not keep up\n",
                   static_cast<unsigned long long>(st.dropped));
    if (!st.error.empty())
      throw vergence::app::job_error("monitor: recording " + recorder.path().string() +
                                     " failed: " + st.error);
  }
  std::fprintf(stderr, "monitor: recorded %llu messages in %s\n",
               static_cast<unsigned long long>(recorder.messages()),
               recorder.path().string().c_str());
}

// An MCAP file, by its magic bytes.
bool is_recording(const std::string& file) {
  std::ifstream in{file, std::ios::binary};
  std::array<char, vergence::record::kMagic.size()> head{};
  if (!in.read(head.data(), head.size())) return false;
  return std::equal(head.begin(), head.end(), vergence::record::kMagic.begin(),
                    [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; });
}

// `head decode FILE.mcap`: the recording's /headlink/frames through link::FrameDecoder, printed
// as a capture's messages are, with the host time and direction of each.
void decode_recording(const std::string& file, bool json) {
  namespace record = vergence::record;
  namespace topics = vergence::topics;
  const std::string_view topic = topics::topic::kHeadlinkFrames;
  try {
    const record::Reader reader{file};
    if (reader.recovery().truncated)
      std::fprintf(stderr, "decode: %s\n", reader.recovery().summary.c_str());
    const record::Channel* frames = nullptr;
    std::string others;
    for (const auto& [id, channel] : reader.channels()) {
      if (channel.topic == topic)
        frames = &channel;
      else
        others += (others.empty() ? "" : ", ") + channel.topic;
    }
    if (frames == nullptr)
      throw vergence::app::usage_error(
          file + " has no " + std::string{topic} +
          " channel, so no headlink frames to decode (`vergence head monitor --record` and "
          "`vergence run` on a robot record one); its channels: " +
          (others.empty() ? "none" : others));
    const auto recorded_hash = frames->metadata.find("schema_hash");
    if (recorded_hash != frames->metadata.end() &&
        recorded_hash->second != hash_text(headlink::kSchemaHash))
      std::fprintf(stderr,
                   "decode: %s was recorded with headlink catalogue %s, this vergence decodes "
                   "with %s: messages may not decode as they were meant\n",
                   file.c_str(), recorded_hash->second.c_str(),
                   hash_text(headlink::kSchemaHash).c_str());
    link::FrameDecoder decoder{[json](const link::DecodedMessage& m) {
      if (json)
        std::cout << link::decoded_json(m, true).dump() << "\n";
      else
        std::printf("%s\n", link::describe_decoded(m, true).c_str());
    }};
    record::ReadFilter filter;
    filter.topics = {std::string{topic}};
    const record::StreamReadStats read =
        record::read_stream(reader, filter, [&](const topics::Message& m) {
          if (const auto* f = m.get<topics::HeadlinkFrame>())
            decoder.push(vergence::robot::wire_frame_of(*f));
        });
    std::cout << std::flush;
    if (read.unknown_channels.count(std::string{topic}) != 0)
      throw vergence::app::usage_error(file + ": channel " + std::string{topic} +
                                       " is not vergence_msgs/msg/HeadlinkFrame in " +
                                       "cdr (its schema: " +
                                       (reader.schemas().count(frames->schema_id) != 0
                                            ? reader.schemas().at(frames->schema_id).name
                                            : std::string{"none"}) +
                                       ")");
    const link::DecodeSummary summary = decoder.summary();
    std::fprintf(stderr, "decode: %zu messages from %zu recorded frames, %llu framing errors",
                 summary.messages, summary.frames,
                 static_cast<unsigned long long>(summary.errors.errors()));
    if (const auto bad = read.undecodable.find(std::string{topic}); bad != read.undecodable.end())
      std::fprintf(stderr, ", %llu recorded frames that do not decode (first: %s)",
                   static_cast<unsigned long long>(bad->second),
                   read.first_error.at(bad->first).c_str());
    std::fprintf(stderr, "\n");
  } catch (const record::RecordError& e) {
    throw vergence::app::usage_error(e.what());  // it names the file
  }
}

// /joint_states from the head's AxisStates: the four head joints as `vergence run` names them,
// stamped with the host's arrival time since the recording started.
vergence::topics::JointState head_joint_state(const headlink::AxisStates& m,
                                              std::chrono::steady_clock::duration since) {
  vergence::topics::JointState j;
  j.header.stamp =
      vergence::topics::Time::from_seconds(std::chrono::duration<double>(since).count());
  j.name = {"head_pan", "head_elevation", "head_vergence_left", "head_vergence_right"};
  for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i) {
    j.position.push_back(headlink::units::from_micro(m.position[i]));
    j.velocity.push_back(headlink::units::from_milli(m.velocity[i]));
  }
  return j;
}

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
          for (const headlink::Hello& h : link::probe_can_nodes(iface))
            std::printf("can:%s node %u firmware %u.%u.%u headlink %u.%u\n", iface.c_str(),
                        h.node_id, h.firmware_major, h.firmware_minor, h.firmware_patch,
                        h.protocol_major, h.protocol_minor);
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
        std::printf(
            "%s",
            link::describe_node(s->client->node_hello(), s->connection.transport->name()).c_str());
        const auto wait = std::chrono::duration_cast<transport::Duration>(
            std::chrono::duration<double>{o->timeout_s});
        if (auto st = first<headlink::NodeStatus>(*s->client, wait)) {
          std::printf("  mode %s, health %s, faults: %s\n", enum_name(st->mode).c_str(),
                      enum_name(st->health).c_str(),
                      link::active_faults_text(st->active_faults).c_str());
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
                        enum_name(static_cast<headlink::AxisId>(i)).c_str(),
                        enum_name(mode).c_str(), headlink::units::from_micro(a->position[i]),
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
    auto record = std::make_shared<std::string>();
    auto live_at = std::make_shared<std::string>();
    add_link_options(c, *o);
    c->add_flag("--json", *json, "one JSON object per message on stdout");
    c->add_option("--duration", *duration,
                  "stop after this many seconds (0: until Ctrl-C or SIGTERM)")
        ->capture_default_str()
        ->check(vergence::app::non_negative_number());
    c->add_option("--record", *record,
                  "also write an MCAP recording: every headlink frame both ways from the first "
                  "Hello on (/headlink/frames, which `vergence head decode FILE` reads) and the "
                  "head's joint states (/joint_states); complete when monitor ends (--duration, "
                  "Ctrl-C, SIGTERM, a lost link)");
    c->add_option("--live", *live_at,
                  "[ADDR:]PORT: serve the head live (Foxglove WebSocket protocol and the "
                  "dashboard page, docs/live.md): /head/status (mode, faults, axes, link), "
                  "/joint_states and /headlink/frames; on 127.0.0.1 unless an address is given");
    c->callback([o, json, duration, record, live_at] {
      run([&] {
        // The recording and the live view: queued sinks, so that a slow disk or client never
        // holds the link's threads. Declared before the session, so that the session's channel
        // (and its tap) goes first.
        const auto epoch = std::chrono::steady_clock::now();
        vergence::topics::Bus bus;
        std::shared_ptr<vergence::record::Recorder> recorder;
        if (!record->empty()) recorder = open_monitor_recording(*record, bus);
        std::shared_ptr<vergence::live::Server> live;
        if (!live_at->empty()) {
          live = vergence::app::start_live_server(*live_at, "monitor", false);
          bus.attach_queued(std::make_shared<vergence::live::LiveSink>(live), 4096);
        }
        const bool publishing = recorder || live;
        // The head's status of the frames, told also when none flows (the monitor sends no
        // heartbeat): the loop below ticks it.
        const auto stamp = vergence::robot::since_epoch(epoch);
        const auto head_status = std::make_shared<vergence::robot::HeadStatusPublisher>(bus, stamp);
        vergence::app::TapFactory tap;
        if (publishing) {
          tap = [&](transport::MessageChannel& channel) {
            if (recorder)
              recorder->set_channel_metadata(vergence::topics::topic::kHeadlinkFrames,
                                             vergence::robot::headlink_channel_metadata(channel));
            return vergence::robot::headlink_frame_publisher(bus, stamp, head_status);
          };
        }
        auto s = open_session(*o, true, tap);
        if (recorder) {
          const headlink::Hello h = s->client->node_hello();
          recorder->add_metadata("vergence.head_monitor",
                                 {{"link", s->connection.transport->name()},
                                  {"node", std::to_string(h.node_id)},
                                  {"node_schema_hash", hash_text(h.schema_hash)},
                                  {"node_protocol_version", std::to_string(h.protocol_major) + "." +
                                                                std::to_string(h.protocol_minor)},
                                  {"node_firmware", std::to_string(h.firmware_major) + "." +
                                                        std::to_string(h.firmware_minor) + "." +
                                                        std::to_string(h.firmware_patch)}});
        }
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
              if (publishing)
                bus.publish(vergence::topics::topic::kJointStates,
                            head_joint_state(m, meta.host_time - epoch));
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
        std::signal(SIGTERM, [](int) { g_interrupted = 1; });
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
          if (publishing)
            head_status->tick(vergence::topics::Time::from_seconds(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch).count()));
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
                      enum_name(status.mode).c_str(), enum_name(status.health).c_str(),
                      link::active_faults_text(status.active_faults).c_str());
          std::printf("%-15s %-10s %14s %12s %6s\n", "axis", "mode", "position", "velocity",
                      "effort");
          for (std::size_t i = 0; i < headlink::kAxisCount; ++i)
            std::printf("%-15s %-10s %14.6f %12.3f %5d%%\n",
                        enum_name(static_cast<headlink::AxisId>(i)).c_str(),
                        enum_name(headlink::status_mode(latest.status[i])).c_str(),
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
        if (publishing) s.reset();  // no more frames: the link is closed
        if (recorder) close_monitor_recording(*recorder, bus);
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
        arrive_and_hold(w, headlink::axis_bit(a), t, after, 30s, *hold);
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
        arrive_and_hold(w, mask, all, after, std::chrono::microseconds{plan.duration_us} + 2s,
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
        // The first AxisStates after the request may predate it: judge from the second on.
        const auto started = transport::SteadyClock::now();
        auto waited = link::wait_for_homing(w, mask, after + 1, started, started + 60s);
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
                      enum_name(mode_of(st, i)).c_str());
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
        // A quick stop holds once at rest: judge from the second AxisStates on.
        auto waited = link::wait_for_rest(w, mask, after + 1, transport::SteadyClock::now() + 10s);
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
          std::printf("active faults: %s\n", link::active_faults_text(st->active_faults).c_str());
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
    auto* c = head->add_subcommand(
        "decode",
        "Turn a `candump -L` log, a stream capture or a recording (MCAP, from `head monitor "
        "--record` or `run` on a robot) into messages");
    c->footer(
        "A recording is known by its magic bytes, whatever its name; its /headlink/frames "
        "channel is decoded, both directions, each message with its recorded host time (s) and "
        "'rx' (from the head controller) or 'tx' (from the host).");
    auto file = std::make_shared<std::string>();
    auto stream = std::make_shared<bool>(false);
    auto json = std::make_shared<bool>(false);
    c->add_option("file", *file, "capture file or recording ('-' for stdin)")->required();
    c->add_flag("--stream", *stream,
                "the file is a raw headlink byte stream (USB/serial), not candump");
    c->add_flag("--json", *json, "one JSON object per message");
    c->callback([=] {
      if (*file != "-" && is_recording(*file)) {
        decode_recording(*file, *json);
        return;
      }
      std::ifstream f;
      std::istream* in = &std::cin;
      if (*file != "-") {
        f.open(*file, std::ios::binary);
        if (!f) throw vergence::app::usage_error("cannot read " + *file);
        in = &f;
      }
      const auto sink = [&](const link::DecodedMessage& m) {
        if (*json)
          std::cout << link::decoded_json(m, !*stream).dump() << "\n";
        else
          std::printf("%s\n", link::describe_decoded(m, !*stream).c_str());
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
