#include "vergence/robot/head_status.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "headlink/faults.hpp"
#include "headlink/units.hpp"
#include "vergence/link/decode.hpp"

namespace vergence::robot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class E>
std::string enum_name(E e) {
  const auto& names = headlink::EnumTraits<E>::kNames;
  const auto i = static_cast<std::size_t>(e);
  return i < names.size() ? std::string{names[i]} : std::to_string(i);
}

std::string axis_fault_text(std::uint16_t bits) {
  std::string t;
  for (const headlink::AxisFaultBit& b : headlink::kAxisFaultBits) {
    if ((bits & b.mask) == 0) continue;
    if (!t.empty()) t += ", ";
    t += b.name;
  }
  return t;
}

double seconds(topics::Time t) {
  return static_cast<double>(t.sec) + static_cast<double>(t.nanosec) * 1e-9;
}

}  // namespace

struct HeadStatusTracker::State {
  explicit State(HeadStatusOptions o)
      : options{o}, decoder{[this](const link::DecodedMessage& m) { take(m); }} {
    status.axis_names = {"head_pan", "head_elevation", "head_vergence_left", "head_vergence_right"};
    status.axis_modes.assign(headlink::kHeadAxisCount, "");
    status.axis_faults.assign(headlink::kHeadAxisCount, "");
    status.measured_position.assign(headlink::kHeadAxisCount, kNaN);
    status.commanded_position.assign(headlink::kHeadAxisCount, kNaN);
  }

  // A decoded message of either direction: what it says of the node or of what was asked.
  void take(const link::DecodedMessage& m) {
    const bool from_node = m.direction == transport::WireFrame::Direction::received;
    if (from_node && m.source != options.node_id) return;
    if (!from_node && m.destination != options.node_id) return;
    const auto id = static_cast<headlink::MessageId>(m.message_id);
    if (from_node && id == headlink::MessageId::axis_states) {
      headlink::AxisStates a;
      if (headlink::decode(m.payload, a) != headlink::Error::ok) {
        ++payload_errors;
        return;
      }
      count_lost(axis_seq, a.seq);
      for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i) {
        status.axis_modes[i] = enum_name(headlink::status_mode(a.status[i]));
        status.axis_faults[i] = axis_fault_text(headlink::status_faults(a.status[i]));
        status.measured_position[i] = headlink::units::from_micro(a.position[i]);
      }
    } else if (from_node && id == headlink::MessageId::node_status) {
      headlink::NodeStatus s;
      if (headlink::decode(m.payload, s) != headlink::Error::ok) {
        ++payload_errors;
        return;
      }
      count_lost(status_seq, s.seq);
      status.node_mode = enum_name(s.mode);
      status.health = enum_name(s.health);
      status.active_faults.clear();
      const auto& names = headlink::EnumTraits<headlink::FaultCode>::kNames;
      for (std::uint32_t i = 1; i < 32; ++i) {
        if ((s.active_faults & (1U << i)) == 0) continue;
        status.active_faults.push_back(i < names.size() ? std::string{names[i]}
                                                        : std::to_string(i));
      }
    } else if (!from_node && id == headlink::MessageId::saccade) {
      headlink::Saccade s;
      if (headlink::decode(m.payload, s) != headlink::Error::ok) return;
      for (std::size_t i = 0; i < headlink::kHeadAxisCount; ++i) {
        if ((s.axis_mask & (1U << i)) != 0)
          status.commanded_position[i] = headlink::units::from_micro(s.target[i]);
      }
    } else if (!from_node && id == headlink::MessageId::move_axis) {
      headlink::MoveAxis mv;
      if (headlink::decode(m.payload, mv) != headlink::Error::ok) return;
      const auto i = static_cast<std::size_t>(mv.axis);
      if (i < headlink::kHeadAxisCount)
        status.commanded_position[i] = headlink::units::from_micro(mv.target);
    }
  }

  void count_lost(std::optional<std::uint16_t>& last, std::uint16_t seq) {
    if (last) {
      const auto gap = static_cast<std::uint16_t>(seq - *last);
      // A gap of half the sequence space or more is a duplicate or a late one, not a loss.
      if (gap > 1 && gap < 0x8000) status.telemetry_lost += gap - 1U;
    }
    last = seq;
  }

  // The link's state at `stamp`, and the status when one is due: period_s after the last, or
  // at once on a change of the link, a mode, the health or the faults since `before`.
  std::optional<topics::HeadStatus> due(const topics::HeadStatus& before, topics::Time stamp) {
    const double t = std::max(seconds(stamp), last_published_s.value_or(-1e300));
    status.silent_s = std::max(0.0, t - last_rx_s.value_or(*first_s));
    status.link_up = last_rx_s.has_value() && status.silent_s <= options.offline_after_s;
    if (seconds(stamp) >= t) status.header.stamp = stamp;  // the topic's stamps never go back
    const bool changed =
        status.link_up != before.link_up || status.node_mode != before.node_mode ||
        status.health != before.health || status.active_faults != before.active_faults ||
        status.axis_modes != before.axis_modes || status.axis_faults != before.axis_faults;
    if (!changed && last_published_s && t - *last_published_s < options.period_s)
      return std::nullopt;
    last_published_s = t;
    return status;
  }

  HeadStatusOptions options;
  link::FrameDecoder decoder;
  topics::HeadStatus status;
  std::optional<std::uint16_t> axis_seq, status_seq;
  std::uint64_t payload_errors = 0;
  std::optional<double> first_s, last_rx_s, last_published_s;
};

HeadStatusTracker::HeadStatusTracker(HeadStatusOptions options)
    : state_{std::make_unique<State>(options)} {}

HeadStatusTracker::~HeadStatusTracker() = default;

std::optional<topics::HeadStatus> HeadStatusTracker::push(const transport::WireFrame& frame,
                                                          topics::Time stamp) {
  State& s = *state_;
  const double t = seconds(stamp);
  if (!s.first_s) s.first_s = t;
  if (frame.direction == transport::WireFrame::Direction::received) {
    ++s.status.frames_received;
    s.last_rx_s = t;
  } else {
    ++s.status.frames_sent;
  }
  const topics::HeadStatus before = s.status;
  s.decoder.push(frame);
  s.status.decode_errors = s.decoder.summary().errors.errors() + s.payload_errors;
  return s.due(before, stamp);
}

std::optional<topics::HeadStatus> HeadStatusTracker::tick(topics::Time stamp) {
  State& s = *state_;
  if (!s.first_s) return std::nullopt;  // nothing to say before the first frame
  const topics::HeadStatus before = s.status;
  return s.due(before, stamp);
}

topics::HeadStatus HeadStatusTracker::status() const {
  return state_->status;
}

}  // namespace vergence::robot
