// The head controller's core: six axes, odometry, camera-trigger latch and the host-heartbeat
// watchdog, driven by two entry points:
//   tick()    — the servo interrupt (10 kHz by default): bounded, constant-time work;
//   the main loop — commands (physical units), planning, service(), status(), captures.
// The board and the HIL emulator call tick() from their timer and the rest from their main
// loop; the Dispatcher (dispatcher.hpp) turns headlink messages into these calls.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "vergence/fw/axis.hpp"
#include "vergence/fw/axis_config.hpp"
#include "vergence/fw/hal.hpp"
#include "vergence/fw/odometry.hpp"
#include "vergence/fw/trajectory.hpp"

namespace vergence::fw {

/// Defaults of the six axes: a fast stereo head (pan, elevation, two vergence axes), the
/// base's steering (position) and drive wheel (velocity). All home by "none" (the power-on
/// position is zero), which suits the emulator; a real head sets its homing method. The values
/// are the parameter catalogue's defaults (headlink/params.hpp), applied in params.cpp.
std::array<AxisConfig, kAxisCount> default_axis_configs();

struct ControllerConfig {
  double servo_hz = kDefaultServoRateHz;  ///< servo tick rate
  std::array<AxisConfig, kAxisCount> axes = default_axis_configs();
  OdometryConfig odometry{};
  double heartbeat_timeout_s = 0.1;  ///< host silence that trips heartbeat_lost
  /// Ticks between planning a move in the main loop and its start in the tick; must cover
  /// the main loop's planning time (2 ms at 10 kHz by default).
  std::uint32_t plan_latency_ticks = 20;
};

/// Outcome of a command, with a reason when refused.
enum class CommandResult : std::uint8_t {
  ok = 0,
  invalid_axis,      ///< axis id out of range
  not_fitted,        ///< axis configured as not fitted
  not_operating,     ///< motion needs the operating state
  not_homed,         ///< the axis must be homed first
  faulted,           ///< a latched fault blocks it; clear faults first
  out_of_limits,     ///< target outside the soft limits, or velocity above the maximum
  wrong_axis_kind,   ///< position command to a velocity axis or the reverse
  busy,              ///< the previous request was not taken yet; retry
  invalid_argument,  ///< not finite, or otherwise malformed
  invalid_state,     ///< the request does not apply in the current state
};
const char* to_string(CommandResult result);

struct AxisStatus {
  DriveState state = DriveState::disabled;
  std::uint32_t faults = 0;
  bool homed = false;
  double position_rad = 0.0;    ///< observer estimate
  double velocity_rad_s = 0.0;  ///< observer estimate
  double effort = 0.0;          ///< PWM duty fraction, -1..1
  double reference_rad = 0.0;   ///< trajectory reference
  double reference_velocity_rad_s = 0.0;
  std::int64_t position_counts = 0;  ///< measured, unwrapped
};

struct ControllerStatus {
  std::uint32_t tick = 0;
  std::uint64_t now_us = 0;  ///< time of the last tick's input sample
  std::array<AxisStatus, kAxisCount> axes{};
  OdometryState odometry{};
  OdometryPose pose{};
  std::uint32_t faults = 0;   ///< OR of every axis' fault bits
  std::uint32_t gpio_in = 0;  ///< the last tick's GPIO inputs (gpio_in:: bits)
  /// Ticks whose odometry sample found the queue full (a stalled main loop, see
  /// OdometryQueue): 0 when the odometry is exactly the per-tick integration.
  std::uint32_t odometry_overflows = 0;
};

/// Positions of every axis at a camera-trigger edge.
struct CaptureEvent {
  std::uint32_t frame_counter = 0;  ///< trigger edges since boot (wraps)
  std::uint32_t missed = 0;         ///< edges not delivered since the previous capture taken
  std::uint64_t trigger_time_us = 0;
  std::array<double, kAxisCount> position_rad{};  ///< interpolated to the edge time
};

struct SaccadeTarget {
  AxisId axis = AxisId::pan;
  double target_rad = 0.0;
};

class Controller {
 public:
  explicit Controller(Hal& hal) : hal_(hal) {}
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Installs a configuration and resets every axis (reads the encoders once). initial_faults
  /// is raised on every fitted axis (e.g. fault::parameter_store_corrupt from the loader).
  void start(const ControllerConfig& config, std::uint32_t initial_faults = 0);
  /// Applies changed axis parameters without resetting the axes (main loop).
  void reconfigure(const ControllerConfig& config);

  /// The servo tick.
  void tick();
  /// Main-loop upkeep: replans a motion the tick refused as late.
  void service();

  // Commands (main loop). Angles in rad, velocities rad/s (drive: wheel rad/s).
  CommandResult enable(AxisId axis) { return request(axis, AxisRequest::enable); }
  CommandResult disable(AxisId axis) { return request(axis, AxisRequest::disable); }
  CommandResult home(AxisId axis) { return request(axis, AxisRequest::home); }
  CommandResult quick_stop(AxisId axis) { return request(axis, AxisRequest::quick_stop); }
  /// Clears the latched faults in `mask` (fault:: bits) whose cause is gone; the others stay.
  /// ok when posted (or nothing to clear); persisting_faults() tells which will stay.
  CommandResult clear_faults(AxisId axis, std::uint32_t mask = fault::kAll) {
    return request(axis, AxisRequest::clear_faults, mask);
  }
  /// clear_mask: the fault bits an AxisRequest::clear_faults clears.
  CommandResult request(AxisId axis, AxisRequest r, std::uint32_t clear_mask = fault::kAll);
  /// Applies r to every fitted axis for which it is valid; ok if at least one took it.
  CommandResult request_all(AxisRequest r, std::uint32_t clear_mask = fault::kAll);
  /// The faults of `mask` latched on an axis whose cause is still present (heartbeat still
  /// missing, e-stop still pressed): a clear request leaves them latched.
  std::uint32_t persisting_faults(AxisId axis, std::uint32_t mask = fault::kAll) const;
  /// Moves a position axis to target within its limits (or lower ones, when > 0).
  CommandResult move_to(AxisId axis, double target_rad, double max_velocity_rad_s = 0.0,
                        double max_accel_rad_s2 = 0.0, double* duration_s = nullptr);
  /// Moves several position axes so that all arrive together; duration_s gets the duration.
  CommandResult saccade(std::span<const SaccadeTarget> targets, double* duration_s = nullptr);
  /// Velocity command: a ramp on a velocity axis, or a jog towards the soft limit (stopping
  /// there) on a position axis. 0 stops.
  CommandResult set_velocity(AxisId axis, double velocity_rad_s, double max_accel_rad_s2 = 0.0);
  /// The host's heartbeat arrived now.
  void heartbeat();

  ControllerStatus status() const;
  /// The latest capture, if one arrived since the last call.
  bool take_capture(CaptureEvent& out);

  const ControllerConfig& config() const { return config_; }
  const Axis& axis(AxisId a) const { return axes_[axis_index(a)]; }
  /// The odometry, with every tick queued so far integrated (main loop).
  const Odometry& odometry() const {
    drain_odometry(odometry_queue_.published());
    return odometry_;
  }
  std::uint32_t tick_count() const { return tick_.load(std::memory_order_acquire); }

 private:
  struct MainAxis {
    TickProfile profile{};  // latest posted profile (counts)
    std::uint32_t start_tick = 0;
    std::uint32_t plan_id = 0;
    bool posted = false;
    double target_counts = 0.0;
    MotionLimits limits{};  // counts/s, counts/s²
  };
  struct Capture {
    std::uint32_t frame = 0;
    std::uint64_t trigger_us = 0;
    std::uint64_t tick_us = 0;
    std::array<std::int64_t, kAxisCount> pos_q16{};
    std::array<std::int32_t, kAxisCount> vel_q16{};
  };

  CommandResult check_axis(AxisId axis) const;
  CommandResult check_motion(AxisId axis, const AxisStatus& s) const;
  MotionState predict_counts(std::size_t i, std::uint32_t at_tick) const;  // counts, counts/tick
  void post_profile(std::size_t i, const TickProfile& p, std::uint32_t start_tick,
                    double target_counts, MotionLimits limits);
  /// The first tick at or after `earliest` at which `n` more profiles may start: at most
  /// kMaxStartsPerTick start in one tick (a start costs the tick ~50 instructions), unless
  /// `n` alone is more (a synchronised saccade starts its axes together). post_profile()
  /// books each start.
  std::uint32_t start_tick_for(std::uint32_t earliest, std::size_t n) const;
  MotionLimits command_limits(std::size_t i, double v_rad_s, double a_rad_s2) const;
  template <typename F>
  void read_consistent(F&& f) const;
  /// Main loop: integrates the ticks' odometry samples queued up to `up_to`.
  void drain_odometry(std::uint32_t up_to) const { odometry_queue_.drain_into(odometry_, up_to); }

  Hal& hal_;
  ControllerConfig config_{};
  std::array<Axis, kAxisCount> axes_{};
  std::array<MainAxis, kAxisCount> main_{};
  /// Profiles booked to start, by start tick modulo the book's size; an entry for another
  /// tick counts as empty (the starts still to come lie within two plan latencies of now,
  /// which the book covers for plan_latency_ticks up to 30).
  static constexpr std::size_t kMaxStartsPerTick = 4;
  struct StartBook {
    std::uint32_t tick = 0;
    std::uint32_t starts = 0;
  };
  std::array<StartBook, 64> start_book_{};
  std::array<double, kAxisCount> counts_per_rad_{};
  // The tick queues its odometry samples; the main loop integrates them, also from const
  // readers (status(), odometry()): deferred work, the same state as if the tick had done it.
  mutable Odometry odometry_{};
  mutable OdometryQueue odometry_queue_{};
  ServoInputs in_{};
  ServoOutputs out_{};
  std::uint32_t heartbeat_timeout_us_ = 100000;
  std::atomic<std::uint32_t> last_heartbeat_us_{0};
  std::atomic<std::uint32_t> tick_{0};
  std::atomic<std::uint32_t> seq_{0};
  std::uint64_t now_us_ = 0;
  std::uint32_t last_edges_ = 0;
  std::atomic<std::uint32_t> capture_seq_{0};
  Capture capture_{};
  std::uint32_t last_frame_taken_ = 0;
  std::uint32_t next_plan_id_ = 1;
};

}  // namespace vergence::fw
