// Generates docs/protocol.md from the catalogue, the framing constants, the golden examples
// and the bus-load calculator, so the specification cannot drift from the code: a test
// compares the checked-in file with this output. Host only.
#pragma once

#include <fmt/format.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "headlink/busload.hpp"
#include "headlink/can.hpp"
#include "headlink/faults.hpp"
#include "headlink/messages.hpp"
#include "headlink/params.hpp"
#include "headlink/stream.hpp"
#include "vectors.hpp"

namespace headlink::spec {

namespace detail {

inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

inline std::string type_text(const FieldShape& s) {
  if (s.is_bytes) return fmt::format("u8 length + ≤{} bytes", s.count);
  if (s.is_array) return fmt::format("{}[{}]", s.type, s.count);
  return std::string(s.type);
}

template <Message M>
std::string message_section() {
  std::string out;
  out += fmt::format("### 0x{:02X} {}\n\n", static_cast<unsigned>(M::kInfo.id), M::kInfo.name);
  out += fmt::format("{} — {}. Payload {}", to_string(M::kInfo.direction), M::kInfo.description,
                     max_payload_size<M>());
  if (min_payload_size<M>() != max_payload_size<M>()) {
    out += fmt::format(" (at least {})", min_payload_size<M>());
  }
  out += " bytes.\n\n";
  out += "| offset | field | type | unit | since | description |\n";
  out += "| ---: | --- | --- | --- | --- | --- |\n";
  std::size_t offset = 0;
  bool variable = false;
  for_each_field<M>([&](const FieldInfo& info, const FieldShape& shape) {
    const std::string off = variable ? std::string("…") : std::to_string(offset);
    out += fmt::format("| {} | `{}` | {} | {} | 1.{} | {} |\n", off, info.name, type_text(shape),
                       info.unit.empty() ? std::string("—") : std::string(info.unit),
                       info.since_minor, info.description);
    offset += shape.max_size;
    if (shape.min_size != shape.max_size) variable = true;
  });
  out += "\n";
  return out;
}

template <class E>
std::string enum_section(std::string_view note = {}) {
  std::string out = fmt::format("- **{}** ({}): ", EnumTraits<E>::kName,
                                sizeof(std::underlying_type_t<E>) == 1 ? "u8" : "u16");
  for (std::size_t i = 0; i < EnumTraits<E>::kNames.size(); ++i) {
    out += fmt::format("{}{} `{}`", i == 0 ? "" : ", ", i, EnumTraits<E>::kNames[i]);
  }
  if (!note.empty()) out += fmt::format(". {}", note);
  out += "\n";
  return out;
}

struct Bit {
  std::uint32_t mask;
  std::string_view name;
};

// "- **title**: bit 0 `a`, bit 3 `b`" for any range of {mask, name}.
template <class Bits>
std::string bits_line(std::string_view title, const Bits& bits) {
  std::string out = fmt::format("- **{}**: ", title);
  bool first = true;
  for (const auto& b : bits) {
    int bit = 0;
    while ((b.mask >> bit) != 1U)
      ++bit;
    out += fmt::format("{}bit {} `{}`", first ? "" : ", ", bit, b.name);
    first = false;
  }
  return out + "\n";
}
inline std::string bits_line(std::string_view title, std::initializer_list<Bit> bits) {
  return bits_line<std::initializer_list<Bit>>(title, bits);
}
inline std::string error_meaning(Error e) {
  switch (e) {
    case Error::ok:
      return "success (counted too)";
    case Error::truncated:
      return "fewer bytes than the message or frame needs";
    case Error::too_long:
      return "more than kMaxPayloadBytes, a stream frame over its maximum, "
             "or an output buffer too small";
    case Error::bad_crc:
      return "CRC-32 of a stream frame or CRC-16 of a CAN transfer failed";
    case Error::bad_framing:
      return "invalid COBS, a CAN frame without tail, wrong toggle, bad "
             "identifier or padding";
    case Error::unknown_message:
      return "message id not in this catalogue";
    case Error::out_of_range:
      return "enum value, bool or byte-string length outside its domain";
    case Error::incompatible_version:
      return "peer's major version differs";
    case Error::schema_mismatch:
      return "same major.minor, different schema hash";
    case Error::out_of_order:
      return "CAN frame that does not continue its transfer (lost or "
             "swapped frames, missing start)";
    case Error::duplicate:
      return "CAN frame or whole transfer received again";
    case Error::timeout:
      return "CAN transfer abandoned after kCanTransferTimeoutUs without frames";
    case Error::incomplete:
      return "CAN transfer replaced by a new start before its end";
    case Error::no_capacity:
      return "every reassembly session busy";
    case Error::wrong_destination:
      return "CAN frame for another node (counted, not an alarm)";
  }
  return "?";
}

inline std::string text_or_dash(std::string_view s) {
  return s.empty() ? std::string("—") : std::string(s);
}

inline std::string flags_text(const ParamSpec& s) {
  std::string out;
  if (s.needs_idle) out += "axis idle";
  if (s.sign) out += std::string(out.empty() ? "" : ", ") + "±1, not 0";
  return text_or_dash(out);
}

inline std::string params_section() {
  std::string o = "## Parameters\n\n";
  o += "Declared once in `protocol/include/headlink/params.hpp`: the firmware binds get and set to "
       "its "
       "configuration from that list, the host names parameters from it (`vergence head params "
       "get|set NAME|ID`, `params dump` writes both), and this table is printed from it. "
       "`ParamGet`/`ParamSet`/`ParamReset` carry the id; a value of another type than the "
       "parameter's is refused (`wrong_type`), so are values out of range (`below_min`, "
       "`above_max`, also for a value that contradicts another parameter: soft_min_rad < "
       "soft_max_rad, integrator_limit ≤ effort_limit, a sign of 0) and, while the axis' bridge "
       "is on, writes of the parameters marked *axis idle* (`read_only`).\n\n";
  o += "### Node parameters\n\n";
  o += "| id | name | type | unit | min | max | default | field | description |\n";
  o += "| --- | --- | --- | --- | ---: | ---: | ---: | --- | --- |\n";
  for (const ParamSpec& s : kNodeParams) {
    o += fmt::format("| 0x{:04X} | `{}` | {} | {} | {} | {} | {} | `{}` | {} |\n", s.id, s.name,
                     EnumTraits<ParamType>::kNames[static_cast<std::size_t>(s.type)],
                     text_or_dash(s.unit), s.min, s.max, s.defaults[0], s.field, s.description);
  }
  o += fmt::format(
      "\n### Axis parameters\n\nThe same fields on every axis, at id 0x{:X}·(axis + 1) + field: "
      "`pan.max_velocity_rad_s` is 0x{:04X}, `drive.max_velocity_rad_s` 0x{:04X}. Defaults per "
      "axis in AxisId order.\n\n",
      kParamAxisStride, find_param(std::string_view{"pan.max_velocity_rad_s"})->id,
      find_param(std::string_view{"drive.max_velocity_rad_s"})->id);
  o += "| field | name | type | unit | min | max | defaults (pan, elevation, vergence_left, "
       "vergence_right, steering, drive) | writable | description |\n";
  o += "| --- | --- | --- | --- | ---: | ---: | --- | --- | --- |\n";
  for (const ParamSpec& s : kAxisParams) {
    std::string defaults;
    for (std::size_t a = 0; a < kAxisCount; ++a)
      defaults += fmt::format("{}{}", a == 0 ? "" : ", ", s.defaults[a]);
    o += fmt::format("| 0x{:02X} | `{}` | {} | {} | {} | {} | {} | {} | {} |\n", s.id, s.name,
                     EnumTraits<ParamType>::kNames[static_cast<std::size_t>(s.type)],
                     text_or_dash(s.unit), s.min, s.max, defaults,
                     s.needs_idle ? std::string("axis idle") : std::string("any time"),
                     s.description);
  }
  return o + "\n";
}

inline std::string faults_section() {
  std::string o = "## Faults\n\n";
  o += "Declared once in `protocol/include/headlink/faults.hpp`. The head controller latches its "
       "fault causes per axis "
       "(global causes on every affected axis); each one is reported on the wire as a "
       "`FaultCode` (`FaultReport.code`, with the cause's bit in `FaultReport.detail`; "
       "`NodeStatus.active_faults` bit i = FaultCode i) and shows in `AxisState.fault_bits` "
       "as an axis_fault bit. `FaultClear.code` selects the causes reported as that code "
       "(`internal`: e-stop and stop timeout), `kAllFaults` every one.\n\n";
  o += "| bit | cause | FaultCode | axis_fault | what raises it | reaction | recovery |\n";
  o += "| ---: | --- | --- | --- | --- | --- | --- |\n";
  for (const FaultCause& c : kFaultCauses) {
    std::string axis_bits;
    for (const AxisFaultBit& b : kAxisFaultBits) {
      if ((c.axis_bits & b.mask) != 0)
        axis_bits += fmt::format("{}`{}`", axis_bits.empty() ? "" : ", ", b.name);
    }
    o += fmt::format("| {} | `{}` | `{}` | {} | {} | {} | {} |\n", static_cast<unsigned>(c.fault),
                     c.name, EnumTraits<FaultCode>::kNames[static_cast<std::size_t>(c.code)],
                     text_or_dash(axis_bits), c.cause, c.reaction, c.recovery);
  }
  o += "\n| FaultCode | name | meaning | raised for |\n| ---: | --- | --- | --- |\n";
  for (std::size_t i = 0; i < kFaultCodeMeanings.size(); ++i) {
    std::string causes;
    for (const FaultCause& c : kFaultCauses) {
      if (static_cast<std::size_t>(c.code) == i)
        causes += fmt::format("{}`{}`", causes.empty() ? "" : ", ", c.name);
    }
    o += fmt::format("| {} | `{}` | {} | {} |\n", i, EnumTraits<FaultCode>::kNames[i],
                     kFaultCodeMeanings[i],
                     causes.empty() ? std::string("— (not raised by this firmware)") : causes);
  }
  return o + "\n";
}

template <Message M>
std::string example(const M& m, std::string_view what) {
  std::string out = fmt::format("**{}** — {}:\n\n```\n", M::kInfo.name, what);
  out += vectors::vector_text(m, what);
  out += "```\n\n";
  return out;
}

}  // namespace detail

inline std::string generate() {
  using detail::Bit;
  std::string o;
  o += "# headlink — the head-controller protocol\n\n";
  o += "<!-- Generated by headlink-spec from protocol/include/headlink/*.hpp; do not edit.\n";
  o += "     Regenerate: build/<dir>/protocol/tools/headlink-spec --output docs/protocol.md\n";
  o += "     (tests/protocol/spec_test.cpp fails while this file and the code disagree). -->\n\n";
  o += fmt::format(
      "Version **{}.{}**, schema hash **{}**. headlink is the one contract between the head "
      "controller firmware and the host: the same headers (`protocol/include/headlink/`, "
      "freestanding C++20, no heap, no exceptions) are compiled by both. Each message is "
      "declared once (`messages.hpp`); that declaration drives encoding, decoding, the size "
      "pins, the schema hash, the dispatch helper, the golden vectors and this document.\n\n",
      kProtocolMajor, kProtocolMinor, vectors::hex32(kSchemaHash));

  o += "## Encoding\n\n";
  o += "- Every field is written explicitly, little-endian, in declaration order; there is no "
       "padding and no struct is ever copied as memory. `bool` is one byte 0 or 1; enums are "
       "their underlying integer and values outside the enum are refused (`out_of_range`); "
       "`T[N]` is N elements in order; a byte string is a u8 length followed by that many "
       "bytes.\n";
  o += "- The struct members hold wire values, so there is no hidden scaling. Units:\n\n";
  o += "| quantity | wire | range / resolution |\n| --- | --- | --- |\n";
  o += "| rotary axis position (pan, elevation, vergence, steering) | i32 µrad | ±2147 rad, "
       "1 µrad (encoders resolve ~100 µrad at the output) |\n";
  o += "| rotary axis velocity | i32 µrad/s; compact: i16 mrad/s | compact ±32.7 rad/s, "
       "1 mrad/s |\n";
  o += "| drive axis position / velocity | i32 µm, µm/s; compact: i16 mm/s | ±2147 m "
       "(wraps; the host unwraps), compact ±32.7 m/s |\n";
  o += "| effort | i16 ‰ of the axis' limit; compact: i8 % | ±100 % |\n";
  o += "| odometry | i32 µm, i32 µrad | ±2147 m, 1 µm; heading wrapped to (−π, π] |\n";
  o += "| time in telemetry | u32 µs of the node clock | wraps after 71.6 min; the host "
       "unwraps against time sync |\n";
  o += "| time in time sync | u64 µs | — |\n\n";
  o += fmt::format(
      "- The largest payload is {} bytes (`kMaxPayloadBytes`); longer payloads "
      "are refused (`too_long`).\n\n",
      kMaxPayloadBytes);

  o += "## Versioning\n\n";
  o += "- A version is major.minor. `Hello` (both directions, first message of a session) "
       "carries both and the schema hash: an FNV-1a hash over every message's id, name, "
       "direction and every field's name, type, shape, unit, minor version and enum value "
       "names.\n";
  o += "- A different **major** is refused (`incompatible_version`) with a message that names "
       "both versions and what to do, e.g. \"head controller speaks headlink 2.1, this host "
       "speaks 1.0: incompatible major versions; update this host to a release that speaks "
       "headlink 2.x\".\n";
  o += "- Within a major, fields are **only appended**, each marked with the minor that added "
       "it (`since`). A reader accepts a longer payload and ignores the extra bytes; a shorter "
       "payload that ends at the boundary of appended fields is accepted and those fields keep "
       "their defaults; a payload that ends inside a field is `truncated`.\n";
  o += "- Same major.minor but a different schema hash is its own error (`schema_mismatch`, "
       "\"the catalogues differ ... rebuild both from the same source\"), never line noise.\n";
  o += "- A change of a field's type, order or meaning, or a removal, needs a new major.\n";
  o += "- `Hello`'s id (0x01) and its first two bytes (major, minor) never change, so any "
       "version can read any other's version and report it.\n\n";

  o += "## Messages\n\n";
  o += "| id | name | direction | bytes | description |\n| --- | --- | --- | ---: | --- |\n";
  []<class... Ms>(MessageList<Ms...>, std::string& out) {
    ((out += fmt::format(
          "| 0x{:02X} | [{}](#0x{:02x}-{}) | {} | {} | {} |\n", static_cast<unsigned>(Ms::kInfo.id),
          Ms::kInfo.name, static_cast<unsigned>(Ms::kInfo.id), detail::lower(Ms::kInfo.name),
          to_string(Ms::kInfo.direction), max_payload_size<Ms>(), Ms::kInfo.description)),
     ...);
  }(Catalogue{}, o);
  o += "\nCommands carry a `tag` that the reply (`Ack`, `SaccadePlanned`, `ParamValue`, "
       "`BootAck`) echoes. Telemetry carries the node's µs clock and a per-stream sequence "
       "number so that loss is visible.\n\n";
  []<class... Ms>(MessageList<Ms...>, std::string& out) {
    ((out += detail::message_section<Ms>()), ...);
  }(Catalogue{}, o);

  o += "## Enumerations and bit sets\n\n";
  o += detail::enum_section<AxisId>("Axis masks: bit i selects AxisId i; head axes are 0–3");
  o += detail::enum_section<AxisMode>();
  o += detail::enum_section<NodeMode>();
  o += detail::enum_section<Health>();
  o += detail::enum_section<AckCode>();
  o += detail::enum_section<ParamType>(
      "`raw` holds the bits: bool 0/1, int32 two's "
      "complement, float32 IEEE-754");
  o += detail::enum_section<ParamError>();
  o += detail::enum_section<FaultCode>("NodeStatus.active_faults bit i = FaultCode i");
  o += detail::enum_section<StreamId>();
  o += detail::enum_section<BootError>();
  o += detail::bits_line(
      "axis_fault (AxisState.fault_bits; bits 0–4 also in "
      "AxisStates.status bits 3–7, whose bits 0–2 are the AxisMode)",
      kAxisFaultBits);
  o += detail::bits_line(
      "capability (Hello.capabilities)",
      {Bit{capability::kCanClassic, "can_classic"}, Bit{capability::kCanFd, "can_fd"},
       Bit{capability::kStream, "stream"}, Bit{capability::kCaptureTrigger, "capture_trigger"},
       Bit{capability::kOdometry, "odometry"}, Bit{capability::kParamStore, "param_store"},
       Bit{capability::kBootloader, "bootloader"}});
  o += fmt::format(
      "- Node ids are 7 bits: {} anonymous, {} the host, {} the head controller by "
      "default, {} broadcast.\n\n",
      kNodeAnonymous, kHostNodeId, kDefaultHeadNodeId, kNodeBroadcast);

  o += detail::params_section();
  o += detail::faults_section();

  o += "## CAN mapping\n\n";
  o += "29-bit extended identifier (a lower value wins arbitration):\n\n";
  o += "| bits | 28–26 | 25–18 | 17–11 | 10–4 | 3–0 |\n| --- | --- | --- | --- | --- | --- |\n";
  o += "| field | priority | message id | destination node | source node | FD padding "
       "count |\n\n";
  o += "- The last data byte of every frame is the **tail byte**: bit 7 start of transfer, "
       "bit 6 end of transfer, bit 5 toggle (1 in the first frame, then alternating), bits 4–0 "
       "the transfer id (per message id at the sender, +1 per transfer, modulo 32).\n";
  o += "- A payload of up to MTU−1 bytes is one frame, without CRC (the CAN CRC covers it). A "
       "longer payload is followed by its CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, "
       "little-endian) and cut into MTU−1 byte chunks, each with its tail byte; the receiver "
       "checks the CRC over the reassembled payload.\n";
  o += "- MTU 8 on classic CAN; on CAN FD any valid length up to 64 (8, 12, 16, 20, 24, 32, "
       "48, 64). When an FD frame's content is not a valid length, zero bytes are inserted "
       "before the tail byte up to the next valid length and their number (0–15) is carried in "
       "identifier bits 3–0, so the reader gets the exact payload (padding would otherwise be "
       "read as appended fields). Only the last frame of a transfer can be padded; classic "
       "frames never are.\n";
  o += fmt::format(
      "- Reassembly keeps one session per (source, message id, destination), in fixed capacity. "
      "A frame that does not continue its session's transfer (toggle or transfer id wrong, no "
      "start seen) is `out_of_order` and abandons the transfer; a repeat of the previous frame "
      "or of a completed transfer (same transfer id within the timeout) is a `duplicate` and is "
      "ignored; a session without frames for {} ms (`kCanTransferTimeoutUs`) is abandoned "
      "(`timeout`). Time comes from the caller.\n",
      kCanTransferTimeoutUs / 1000);
  o += "- Priorities:\n\n| priority | messages |\n| ---: | --- |\n";
  for (unsigned p = 0; p < 8; ++p) {
    std::string names;
    []<class... Ms>(MessageList<Ms...>, unsigned pr, std::string& n) {
      ((static_cast<unsigned>(can::default_priority(Ms::kInfo.id)) == pr
            ? (n += (n.empty() ? "" : ", ") + std::string(Ms::kInfo.name), 0)
            : 0),
       ...);
    }(Catalogue{}, p, names);
    if (!names.empty()) o += fmt::format("| {} | {} |\n", p, names);
  }
  o += "\n";

  o += "## Stream mapping (USB bulk, UART, pty)\n\n";
  o += "- Frame: `message_id u8 | source u8 | destination u8 | payload | CRC-32 u32 LE`; the "
       "CRC-32 (IEEE 802.3, as zlib) covers header and payload.\n";
  o += fmt::format(
      "- On the wire: COBS(frame) followed by one 0x00 delimiter; no 0x00 occurs inside. At "
      "most {} bytes before COBS, {} on the wire. The decoder takes a byte at a time; garbage, "
      "an over-long frame (`too_long`), invalid COBS (`bad_framing`), a short frame "
      "(`truncated`) or a CRC failure (`bad_crc`) are reported once, at the delimiter that "
      "ends them, and decoding starts afresh after it. Idle delimiters are ignored, so a "
      "sender may emit a 0x00 first to flush a line.\n\n",
      stream::kMaxFrameBytes, stream::kMaxEncodedBytes);

  o += "## Errors\n\nEvery decode, deframe and reassembly step returns one `headlink::Error`; "
       "`ErrorCounters` counts each kind.\n\n| error | meaning |\n| --- | --- |\n";
  for (std::size_t i = 0; i < kErrorKinds; ++i) {
    const auto e = static_cast<Error>(i);
    o += fmt::format("| `{}` | {} |\n", to_string(e), detail::error_meaning(e));
  }
  o += "\n";

  o += "## Timing defaults\n\n| what | value |\n| --- | --- |\n";
  o += fmt::format("| host Heartbeat period | {} ms |\n", kHeartbeatPeriodUs / 1000);
  o += fmt::format("| node watchdog (no Heartbeat → quick stop, NodeMode safe_stop) | {} ms |\n",
                   kWatchdogTimeoutUs / 1000);
  o += fmt::format("| NodeStatus period | {} ms |\n", kNodeStatusPeriodUs / 1000);
  o += fmt::format("| host declares the node lost after | {} ms without NodeStatus |\n",
                   kNodeOfflineAfterUs / 1000);
  o += fmt::format("| AxisStates, Odometry default rate | {} Hz |\n", kDefaultTelemetryRateHz);
  o += fmt::format("| CAN transfer timeout | {} ms |\n\n", kCanTransferTimeoutUs / 1000);

  o += "## Worked examples\n\nNode 10 is the head controller, node 1 the host; transfer id 5. "
       "`can8` lines are classic frames, `can64` CAN FD frames (identifier, then data bytes), "
       "`stream` the bytes on a serial line.\n\n";
  o += detail::example(vectors::example_heartbeat(), "seq 1000");
  o += detail::example(vectors::example_move_axis(), "pan to 30° at 3 rad/s");
  o += detail::example(vectors::example_axis_states(), "head moving, robot driving");
  o += "Every message has its vectors in `tests/protocol/vectors/`.\n\n";

  o += "## Bus load\n\nWorst-case bit stuffing (Davis et al. 2007 for classic frames; ISO "
       "11898-1:2015 frame format for FD), 29-bit identifiers, interframe space included; "
       "`headlink-busload` computes it for any configuration (`--json` for machines).\n\n";
  o += "| message | rate Hz | payload | classic frames | classic 1 Mbit/s | FD frames | FD "
       "1/5 Mbit/s |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const auto& s : busload::kDefaultStreams) {
    const auto l = busload::stream_load(s);
    o +=
        fmt::format("| {} | {:.0f} | {} | {} | {:.2f} % | {} | {:.2f} % |\n",
                    find_message(static_cast<std::uint8_t>(s.id))->name, l.rate_hz, l.payload_bytes,
                    l.classic_frames, 100.0 * l.classic_s_per_s, l.fd_frames, 100.0 * l.fd_s_per_s);
  }
  const auto total = busload::total_load(busload::kDefaultStreams);
  o += fmt::format("| **total** | | | | **{:.2f} %** | | **{:.2f} %** |\n\n", 100.0 * total.classic,
                   100.0 * total.fd);
  o += fmt::format(
      "The default set stays under the {:.0f} % design limit of classic CAN at 1 Mbit/s "
      "(asserted by tests/protocol/busload_test.cpp), with little margin: the compact "
      "AxisStates message (all six axes in 8 classic frames) is what makes 200 Hz fit; the "
      "detailed AxisState is for diagnostics at low rates. Commands are not included.\n",
      100.0 * busload::kClassicLoadLimit);
  return o;
}

}  // namespace headlink::spec
