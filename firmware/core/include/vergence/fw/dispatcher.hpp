// Serves headlink: decodes each incoming message (id + payload + source + time, no framing)
// with the catalogue's own headlink::dispatch into one short handler per message, which calls
// the controller and the parameter table and replies; and sends telemetry at the configured
// rates with per-stream sequence numbers. Framing-agnostic: messages go out through
// Transport::send(id, payload); the board and the emulator add CAN or stream framing.
//
// Units: headlink carries µrad, µrad/s and (drive axis) µm, µm/s at the wheel; the controller
// works in rad and wheel rad (headlink/units.hpp scales, wheel_radius_m converts).
#pragma once

#include <array>
#include <cstdint>

#include "headlink/error.hpp"
#include "headlink/messages.hpp"
#include "vergence/fw/controller.hpp"
#include "vergence/fw/hal.hpp"
#include "vergence/fw/params.hpp"

namespace vergence::fw {

/// Who this node is (sent in Hello).
struct NodeIdentity {
  std::uint8_t node_id = headlink::kDefaultHeadNodeId;
  std::uint16_t board_id = 2;  ///< 1 = STM32F405 head, 2 = emulator
  std::uint8_t firmware_major = 0, firmware_minor = 1, firmware_patch = 0;
  std::array<std::uint8_t, 8> build_id{};
  std::uint32_t capabilities = headlink::capability::kCaptureTrigger |
                               headlink::capability::kOdometry | headlink::capability::kParamStore;
};

/// Optional board services the dispatcher cannot provide itself.
class BoardServices {
 public:
  /// Reboots into the bootloader (BootEnter with the right magic). Returns false if this
  /// board has no bootloader; on success it does not return on the MCU.
  virtual bool enter_bootloader() = 0;

 protected:
  ~BoardServices() = default;
};

class Dispatcher {
 public:
  /// `config` is the live configuration (parameters write into it and then reconfigure the
  /// controller). The controller must have been started with it.
  Dispatcher(Controller& controller, Hal& hal, ControllerConfig& config,
             BoardServices* board = nullptr)
      : c_(controller), hal_(hal), config_(config), board_(board) {}

  /// Boot: remembers identity and boot counter, sends Hello.
  void begin(const NodeIdentity& identity, std::uint32_t boot_counter);
  /// Main loop: drains the transport, serves each message, sends telemetry that is due,
  /// fault reports and captures, and runs Controller::service().
  void poll();
  /// Serves one message (poll() calls it; tests may too).
  void handle(const ReceivedMessage& msg);

  /// Decode outcomes per headlink::Error kind, and messages the transport refused.
  const headlink::ErrorCounters& decode_counters() const { return decode_counters_; }
  std::uint32_t send_failures() const { return send_failures_; }
  /// Rate of a stream in Hz (0 = off).
  std::uint16_t stream_rate_hz(headlink::StreamId s) const;

 private:
  struct Stream {
    std::uint16_t rate_hz = 0;
    std::uint64_t next_us = 0;
    std::uint16_t seq = 0;
  };

  /// What a handler may need besides its message: the raw message and the controller's state
  /// when it arrived.
  struct Request {
    const ReceivedMessage& msg;
    ControllerStatus status;
  };

  // One handler per message the node serves; headlink::dispatch decodes and calls them.
  void on(const headlink::Hello& peer, const Request& r);
  void on(const headlink::Heartbeat& m, const Request& r);
  void on(const headlink::MoveAxis& m, const Request& r);
  void on(const headlink::Saccade& m, const Request& r);
  void on(const headlink::SetVelocity& m, const Request& r);
  void on(const headlink::QuickStop& m, const Request& r);
  void on(const headlink::EnableAxes& m, const Request& r);
  void on(const headlink::HomeAxes& m, const Request& r);
  void on(const headlink::TelemetryConfig& m, const Request& r);
  void on(const headlink::TimeSyncRequest& m, const Request& r);
  void on(const headlink::ParamGet& m, const Request& r);
  void on(const headlink::ParamSet& m, const Request& r);
  void on(const headlink::ParamSave& m, const Request& r);
  void on(const headlink::ParamReset& m, const Request& r);
  void on(const headlink::FaultClear& m, const Request& r);
  void on(const headlink::BootEnter& m, const Request& r);
  /// BootErase/Write/Verify/Jump, refused (not_in_bootloader) without being decoded.
  void refuse_boot_step(const Request& r);

  /// Whether a message has a handler, and whether the message with this id has one.
  // (A function, not a variable template: its body is a complete-class context, where
  // clang too can look up on(); dispatcher.cpp defines it.)
  template <class M>
  static constexpr bool handles();
  template <class... Ms>
  bool serves(headlink::MessageList<Ms...> catalogue, headlink::MessageId id) const;

  template <class M>
  void send(const M& m);
  void ack(std::uint16_t tag, headlink::MessageId request, headlink::AckCode code,
           std::uint16_t detail = 0);
  /// Ack of a command: its tag and id.
  template <class M>
  void reply(const M& request, headlink::AckCode code, std::uint16_t detail = 0);
  void send_param_value(std::uint16_t tag, std::uint16_t param_id, ParamError err);
  void send_telemetry(std::uint64_t now_us);
  void send_fault_changes(const ControllerStatus& s);
  void send_capture();
  headlink::AckCode for_each_axis(std::uint8_t mask, AxisRequest r, std::uint16_t& detail);
  double to_rad(std::size_t axis, std::int32_t wire) const;  // µrad or µm -> rad
  std::int32_t to_wire(std::size_t axis, double rad) const;  // rad -> µrad or µm

  Controller& c_;
  Hal& hal_;
  ControllerConfig& config_;
  BoardServices* board_;
  NodeIdentity identity_{};
  std::uint32_t boot_counter_ = 0;
  std::uint64_t boot_us_ = 0;
  std::array<Stream, 5> streams_{};  // indexed by headlink::StreamId
  std::uint16_t fault_seq_ = 0;
  std::array<std::uint32_t, kAxisCount> reported_faults_{};
  std::size_t axis_state_next_ = 0;
  OdometryState last_odometry_{};
  headlink::ErrorCounters decode_counters_{};
  std::uint32_t send_failures_ = 0;
};

/// Mapping of the core's states and results onto headlink's enums (also used by tests). The
/// fault bits map through the fault catalogue (headlink/faults.hpp: fault_code_of,
/// fault_mask_of, axis_fault_bits_of).
headlink::AxisMode to_axis_mode(const AxisStatus& s, bool fitted,
                                TrajectoryRunner::Mode reference_mode);
headlink::AckCode to_ack_code(CommandResult r);
headlink::ParamError to_wire_param_error(ParamError e);

}  // namespace vergence::fw
