#include "vergence/link/decode.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iterator>

#include "headlink/can.hpp"
#include "headlink/faults.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace vergence::link {
namespace {

template <class T>
nlohmann::json field_json(const T& value) {
  if constexpr (headlink::WireEnum<T>) {
    const auto index = static_cast<std::size_t>(value);
    const auto& names = headlink::EnumTraits<T>::kNames;
    if (index < names.size()) return std::string{names[index]};
    return static_cast<std::int64_t>(index);
  } else if constexpr (std::is_same_v<T, bool>) {
    return value;
  } else if constexpr (std::is_same_v<T, headlink::MessageId>) {
    const auto* info = headlink::find_message(static_cast<std::uint8_t>(value));
    if (info != nullptr) return std::string{info->name};
    return static_cast<int>(value);
  } else if constexpr (std::is_integral_v<T>) {
    return value;
  } else if constexpr (requires { value.view(); }) {  // Bytes<N>
    std::string hex;
    for (const auto b : value.view()) {
      char t[3];
      std::snprintf(t, sizeof t, "%02x", b);
      hex += t;
    }
    return hex;
  } else {  // std::array
    nlohmann::json list = nlohmann::json::array();
    for (const auto& v : value)
      list.push_back(field_json(v));
    return list;
  }
}

struct JsonVisitor {
  nlohmann::json& out;
  template <class T>
  void operator()(const T& value, const headlink::FieldInfo& info) {
    out[std::string{info.name}] = field_json(value);
  }
};

template <class... Ms>
bool decode_any(headlink::MessageList<Ms...>, std::uint8_t id,
                std::span<const std::uint8_t> payload, nlohmann::json& out) {
  bool found = false;
  (
      [&] {
        if (found || static_cast<std::uint8_t>(Ms::kInfo.id) != id) return;
        found = true;
        Ms m{};
        const auto error = headlink::decode(payload, m);
        out["message"] = std::string{Ms::kInfo.name};
        if (error != headlink::Error::ok) {
          out["error"] = std::string{headlink::to_string(error)};
          out["bytes"] = payload.size();
          return;
        }
        nlohmann::json fields = nlohmann::json::object();
        JsonVisitor v{fields};
        Ms::fields(static_cast<const Ms&>(m), v);
        out["fields"] = std::move(fields);
      }(),
      ...);
  return found;
}

}  // namespace

nlohmann::json message_json(std::uint8_t message_id, std::span<const std::uint8_t> payload) {
  nlohmann::json out = nlohmann::json::object();
  if (!decode_any(headlink::Catalogue{}, message_id, payload, out)) {
    out["message_id"] = message_id;
    out["error"] = "unknown message";
    out["bytes"] = payload.size();
  }
  return out;
}

std::string describe_message(std::uint8_t message_id, std::span<const std::uint8_t> payload) {
  const auto j = message_json(message_id, payload);
  if (!j.contains("message")) {
    char text[64];
    std::snprintf(text, sizeof text, "unknown message 0x%02X (%zu bytes)", message_id,
                  payload.size());
    return text;
  }
  std::string out = j["message"].get<std::string>();
  if (j.contains("error")) {
    return out + ": decode error " + j["error"].get<std::string>() + " (" +
           std::to_string(payload.size()) + " bytes)";
  }
  for (const auto& [name, value] : j["fields"].items()) {
    out += " " + name + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  }
  return out;
}

namespace {

bool parse_hex(std::string_view text, std::uint32_t& value) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  return ec == std::errc{} && ptr == text.data() + text.size();
}

}  // namespace

std::optional<CandumpRecord> parse_candump_line(const std::string& line, std::string& error) {
  CandumpRecord r;
  // (seconds.micro) interface frame
  if (line.size() < 3 || line[0] != '(') {
    error = "expected '(timestamp) interface frame' as written by `candump -L`";
    return std::nullopt;
  }
  const auto close = line.find(')');
  if (close == std::string::npos) {
    error = "unterminated timestamp";
    return std::nullopt;
  }
  try {
    std::size_t used = 0;
    r.time_s = std::stod(line.substr(1, close - 1), &used);
    if (used != close - 1) throw std::invalid_argument{"trailing"};
  } catch (const std::exception&) {
    error = "bad timestamp '" + line.substr(1, close - 1) + "'";
    return std::nullopt;
  }
  // candump stamps are seconds since the epoch; anything negative, not finite or beyond what
  // microseconds in 64 bits can hold (with a wide margin) is a corrupt line, not a time.
  constexpr double kMaxTimestampS = 1e12;
  if (!std::isfinite(r.time_s) || r.time_s < 0 || r.time_s > kMaxTimestampS) {
    error = "timestamp '" + line.substr(1, close - 1) + "' out of range (0 to 1e12 s)";
    return std::nullopt;
  }
  const auto iface_start = line.find_first_not_of(' ', close + 1);
  const auto iface_end =
      iface_start == std::string::npos ? iface_start : line.find(' ', iface_start);
  if (iface_end == std::string::npos) {
    error = "missing interface or frame after the timestamp";
    return std::nullopt;
  }
  r.interface = line.substr(iface_start, iface_end - iface_start);
  std::string frame = line.substr(iface_end + 1);
  while (!frame.empty() && (frame.back() == '\r' || frame.back() == ' '))
    frame.pop_back();
  const auto hash = frame.find('#');
  if (hash == std::string::npos) {
    error = "frame '" + frame + "' has no '#'";
    return std::nullopt;
  }
  std::uint32_t id = 0;
  if (!parse_hex(std::string_view{frame}.substr(0, hash), id) || (hash != 3 && hash != 8)) {
    error = "bad CAN identifier '" + frame.substr(0, hash) + "' (3 or 8 hex digits)";
    return std::nullopt;
  }
  r.frame.id = id;
  r.frame.extended = hash == 8;
  std::size_t data_at = hash + 1;
  if (data_at < frame.size() && frame[data_at] == '#') {
    r.frame.fd = true;
    std::uint32_t flags = 0;
    if (data_at + 1 >= frame.size() ||
        !parse_hex(std::string_view{frame}.substr(data_at + 1, 1), flags)) {
      error = "CAN FD frame '" + frame + "' lacks its flags digit after '##'";
      return std::nullopt;
    }
    r.frame.bitrate_switch = (flags & 1U) != 0;
    data_at += 2;
  } else if (data_at < frame.size() && frame[data_at] == 'R') {
    error = "remote frames carry no headlink data";
    return std::nullopt;
  }
  const std::string data = frame.substr(data_at);
  const std::size_t max = r.frame.fd ? 64 : 8;
  if (data.size() % 2 != 0 || data.size() / 2 > max) {
    error =
        "bad data '" + data + "' (pairs of hex digits, at most " + std::to_string(max) + " bytes)";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < data.size(); i += 2) {
    std::uint32_t b = 0;
    if (!parse_hex(std::string_view{data}.substr(i, 2), b)) {
      error = "bad data byte '" + data.substr(i, 2) + "'";
      return std::nullopt;
    }
    r.frame.data[i / 2] = static_cast<std::uint8_t>(b);
  }
  r.frame.size = static_cast<std::uint8_t>(data.size() / 2);
  if (r.frame.fd && !transport::is_valid_fd_size(r.frame.size)) {
    error = "CAN FD frame of " + std::to_string(r.frame.size) + " bytes is not a valid FD length";
    return std::nullopt;
  }
  return r;
}

DecodeSummary decode_candump_log(std::istream& in, const MessageSink& sink) {
  DecodeSummary summary;
  headlink::can::Reassembler<32> reassembler{headlink::can::ReassemblerConfig{
      headlink::kHostNodeId, true, headlink::kCanTransferTimeoutUs}};
  std::string line;
  while (std::getline(in, line)) {
    ++summary.lines;
    if (line.empty()) continue;
    std::string error;
    const auto record = parse_candump_line(line, error);
    if (!record) {
      if (summary.bad_lines++ == 0)
        summary.first_bad_line = "line " + std::to_string(summary.lines) + ": " + error;
      continue;
    }
    if (!record->frame.extended) continue;  // not headlink
    ++summary.frames;
    headlink::can::Frame f;
    f.id = record->frame.id;
    f.size = record->frame.size;
    f.fd = record->frame.fd;
    std::copy_n(record->frame.data.begin(), f.size, f.data.begin());
    const auto now_us = static_cast<std::uint64_t>(record->time_s * 1e6);
    const auto r = reassembler.push(f, now_us);
    if (!r.complete) continue;
    ++summary.messages;
    sink({static_cast<double>(r.transfer.timestamp_us) * 1e-6,
          r.transfer.message_id,
          r.transfer.source,
          r.transfer.destination,
          {r.transfer.payload.begin(), r.transfer.payload.end()},
          std::nullopt});
  }
  summary.errors = reassembler.counters();
  return summary;
}

DecodeSummary decode_stream_capture(std::istream& in, const MessageSink& sink) {
  DecodeSummary summary;
  headlink::stream::Deframer deframer;
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>{in}, {}};
  summary.frames = bytes.size();
  deframer.push(bytes, 0, [&](const headlink::Envelope& e) {
    ++summary.messages;
    sink({0,
          e.message_id,
          e.source,
          e.destination,
          {e.payload.begin(), e.payload.end()},
          std::nullopt});
  });
  summary.errors = deframer.counters();
  return summary;
}

struct FrameDecoder::State {
  explicit State(MessageSink s) : sink{std::move(s)} {}
  MessageSink sink;
  // One of each per direction (sent, received).
  std::array<headlink::can::Reassembler<32>, 2> can{
      headlink::can::Reassembler<32>{headlink::can::ReassemblerConfig{
          headlink::kHostNodeId, true, headlink::kCanTransferTimeoutUs}},
      headlink::can::Reassembler<32>{headlink::can::ReassemblerConfig{
          headlink::kHostNodeId, true, headlink::kCanTransferTimeoutUs}}};
  std::array<headlink::stream::Deframer, 2> stream{};
  DecodeSummary summary;
};

FrameDecoder::FrameDecoder(MessageSink sink) : state_{std::make_unique<State>(std::move(sink))} {}
FrameDecoder::~FrameDecoder() = default;

void FrameDecoder::push(const transport::WireFrame& frame) {
  State& s = *state_;
  ++s.summary.frames;
  const auto side = static_cast<std::size_t>(frame.direction);
  const auto now_us = transport::steady_us(frame.host_time);
  const auto deliver = [&](std::uint64_t start_us, std::uint8_t id, std::uint8_t source,
                           std::uint8_t destination, std::span<const std::uint8_t> payload) {
    ++s.summary.messages;
    DecodedMessage m{static_cast<double>(start_us) * 1e-6,
                     id,
                     source,
                     destination,
                     {payload.begin(), payload.end()},
                     frame.direction};
    s.sink(m);
  };
  if (frame.kind == transport::WireFrame::Kind::serial ||
      frame.kind == transport::WireFrame::Kind::usb) {
    s.stream[side].push(frame.bytes, now_us, [&](const headlink::Envelope& e) {
      deliver(e.timestamp_us, e.message_id, e.source, e.destination, e.payload);
    });
    return;
  }
  if (!frame.can_extended || frame.bytes.size() > headlink::can::kFdMtu) return;  // not headlink
  headlink::can::Frame f;
  f.id = frame.can_id;
  f.size = static_cast<std::uint8_t>(frame.bytes.size());
  f.fd = frame.kind == transport::WireFrame::Kind::can_fd;
  std::copy(frame.bytes.begin(), frame.bytes.end(), f.data.begin());
  const auto r = s.can[side].push(f, now_us);
  if (!r.complete) return;
  deliver(r.transfer.timestamp_us, r.transfer.message_id, r.transfer.source, r.transfer.destination,
          r.transfer.payload);
}

DecodeSummary FrameDecoder::summary() const {
  DecodeSummary out = state_->summary;
  for (const auto* counters : {&state_->can[0].counters(), &state_->can[1].counters(),
                               &state_->stream[0].counters(), &state_->stream[1].counters()})
    for (std::size_t i = 0; i < out.errors.counts.size(); ++i)
      out.errors.counts[i] += counters->counts[i];
  return out;
}

namespace {

const char* direction_text(transport::WireFrame::Direction d) {
  return d == transport::WireFrame::Direction::sent ? "tx" : "rx";
}

}  // namespace

std::string describe_decoded(const DecodedMessage& m, bool with_time) {
  char head[400];
  const std::string dir = m.direction ? std::string{direction_text(*m.direction)} + " " : "";
  if (with_time)
    std::snprintf(head, sizeof head, "(%.6f) %s%u->%u ", m.time_s, dir.c_str(), m.source,
                  m.destination);
  else
    std::snprintf(head, sizeof head, "%s%u->%u ", dir.c_str(), m.source, m.destination);
  return head + describe_message(m.message_id, m.payload);
}

nlohmann::json decoded_json(const DecodedMessage& m, bool with_time) {
  auto j = message_json(m.message_id, m.payload);
  j["source"] = m.source;
  j["destination"] = m.destination;
  if (with_time) j["time_s"] = m.time_s;
  if (m.direction) j["direction"] = direction_text(*m.direction);
  return j;
}

std::string describe_node(const headlink::Hello& h, const std::string& where) {
  char identity[160];
  std::snprintf(identity, sizeof identity,
                "  firmware %u.%u.%u, board %u, headlink %u.%u (schema %08x), boot #%u\n",
                h.firmware_major, h.firmware_minor, h.firmware_patch, h.board_id, h.protocol_major,
                h.protocol_minor, h.schema_hash, h.boot_counter);
  return "head controller node " + std::to_string(h.node_id) + " on " + where + "\n" + identity;
}

std::string active_faults_text(std::uint32_t active_faults) {
  const auto names = headlink::active_fault_names(active_faults);
  return names.view().empty() ? "none" : std::string{names.view()};
}

}  // namespace vergence::link
