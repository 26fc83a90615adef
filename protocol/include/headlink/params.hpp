// The head controller's parameter catalogue: every parameter declared once, with its id (on
// the wire in ParamGet/ParamSet/ParamValue/ParamReset), name, type, unit, range, default and
// the configuration field it is. The firmware binds get/set to its configuration from this
// list (firmware/core/src/params.cpp), the host names parameters from it (`vergence head
// params`), and docs/protocol.md prints it (protocol/tools/spec.hpp).
//
// Ids: node parameters 0x0001..0x00FF; axis parameters 0x0100·(axis + 1) + field, the same
// fields on each of the six axes, so pan.max_velocity_rad_s is 0x0108 and
// drive.max_velocity_rad_s 0x0608. Names: a node parameter by its own name
// ("heartbeat_timeout_s"), an axis one as axis.field ("pan.max_velocity_rad_s").
//
// The declaration is visited like the messages' fields(): node_params(v) and axis_params(v)
// call v(spec, field) once per parameter, where field is a generic accessor of the
// configuration member (`[](auto& c) -> auto& { return c.heartbeat_timeout_s; }`). The
// catalogue thereby names the member without knowing the firmware's types; the firmware
// instantiates the accessor on its ControllerConfig / AxisConfig (a parameter whose member
// is missing fails to compile), the host never does.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "headlink/messages.hpp"

namespace headlink {

inline constexpr std::uint16_t kParamAxisStride = 0x100;
/// Axis parameter fields are 0x01..kParamMaxField within an axis' block.
inline constexpr std::uint16_t kParamMaxField = 0x3F;

/// One parameter as declared. For an axis parameter `id` is the field number within the
/// axis' block and `defaults` holds one value per AxisId; a node parameter has its id and
/// its default in defaults[0].
struct ParamDecl {
  std::uint16_t id = 0;
  std::string_view name;
  ParamType type = ParamType::float32;
  std::string_view unit;
  double min = 0.0;
  double max = 0.0;
  std::array<double, kAxisCount> defaults{};
  /// Structural: changes the position scale or the axis' kind, so it is refused
  /// (ParamError::read_only on the wire) while the axis' bridge is on.
  bool needs_idle = false;
  /// A sign (int32 ±1): 0 is refused although it lies in the range.
  bool sign = false;
  std::string_view description;
};

/// A declaration with the configuration member it is bound to, as the firmware spells it
/// ("odometry.wheelbase_m").
struct ParamSpec : ParamDecl {
  std::string_view field;
};

namespace detail {
constexpr std::array<double, kAxisCount> every_axis(double v) {
  return {v, v, v, v, v, v};
}
}  // namespace detail

/// Expands to the two trailing arguments of a visit: the member's spelling and its accessor.
// clang-format off
#define HEADLINK_PARAM_FIELD(member) #member, [](auto& c) -> auto& { return c.member; }
// clang-format on

/// Node parameters: v(const ParamDecl&, std::string_view field, accessor of ControllerConfig).
template <class V>
constexpr void node_params(V&& v) {
  using detail::every_axis;
  v(ParamDecl{0x0001, "heartbeat_timeout_s", ParamType::float32, "s", 0.01, 10.0, every_axis(0.1),
              false, false, "host silence that trips heartbeat_lost on every axis"},
    HEADLINK_PARAM_FIELD(heartbeat_timeout_s));
  v(ParamDecl{0x0010, "wheelbase_m", ParamType::float32, "m", 0.05, 10.0, every_axis(0.5), false,
              false, "odometry: rear (drive) axle to the steered axle"},
    HEADLINK_PARAM_FIELD(odometry.wheelbase_m));
  v(ParamDecl{0x0011, "wheel_radius_m", ParamType::float32, "m", 0.005, 2.0, every_axis(0.1), false,
              false, "drive wheel radius; scales the drive axis' µm to wheel rad"},
    HEADLINK_PARAM_FIELD(odometry.wheel_radius_m));
  v(ParamDecl{0x0012, "max_steering_rad", ParamType::float32, "rad", 0.01, 1.0471975511965976,
              every_axis(1.0), false, false, "odometry clamps steering angles to ±this (≤ 60°)"},
    HEADLINK_PARAM_FIELD(odometry.max_steering_rad));
}

/// Axis parameters, the same fields on every axis: v(const ParamDecl&, std::string_view field,
/// accessor of AxisConfig). Ranges are what the loop and the planner can use safely, not what
/// a particular robot needs. Defaults per axis: pan, elevation, vergence_left,
/// vergence_right, steering, drive.
template <class V>
constexpr void axis_params(V&& v) {
  using detail::every_axis;
  using T = ParamType;
  constexpr bool kIdle = true;
  // Structure of the axis.
  v(ParamDecl{0x01, "fitted", T::boolean, "", 0, 1, every_axis(1), kIdle, false,
              "false: the axis stays disabled whatever is asked"},
    HEADLINK_PARAM_FIELD(fitted));
  v(ParamDecl{0x02,
              "kind",
              T::uint32,
              "0 position, 1 velocity",
              0,
              1,
              {0, 0, 0, 0, 0, 1},
              kIdle,
              false,
              "position servo following profiles, or velocity servo with a ramp"},
    HEADLINK_PARAM_FIELD(kind));
  v(ParamDecl{0x03, "counts_per_rev", T::float32, "counts", 4.0, 1048576.0, every_axis(8192), kIdle,
              false, "encoder counts per motor revolution (quadrature)"},
    HEADLINK_PARAM_FIELD(counts_per_rev));
  v(ParamDecl{0x04,
              "gear_ratio",
              T::float32,
              "",
              0.01,
              10000.0,
              {20, 20, 20, 20, 50, 20},
              kIdle,
              false,
              "motor revolutions per joint revolution"},
    HEADLINK_PARAM_FIELD(gear_ratio));
  v(ParamDecl{0x05, "direction", T::int32, "±1", -1, 1, every_axis(1), kIdle, true,
              "+1: positive joint motion counts up; -1: reversed"},
    HEADLINK_PARAM_FIELD(direction));
  // Limits.
  v(ParamDecl{0x06,
              "soft_min_rad",
              T::float32,
              "rad",
              -1e9,
              1e9,
              {-2.97, -1.05, -0.17, -0.17, -0.61, -1e9},
              false,
              false,
              "targets below are refused; below soft_max_rad"},
    HEADLINK_PARAM_FIELD(soft_min_rad));
  v(ParamDecl{0x07,
              "soft_max_rad",
              T::float32,
              "rad",
              -1e9,
              1e9,
              {2.97, 1.05, 0.70, 0.70, 0.61, 1e9},
              false,
              false,
              "targets above are refused; above soft_min_rad"},
    HEADLINK_PARAM_FIELD(soft_max_rad));
  v(ParamDecl{0x08,
              "max_velocity_rad_s",
              T::float32,
              "rad/s",
              1e-3,
              1000.0,
              {8, 6, 10, 10, 2, 30},
              false,
              false,
              "planner and velocity-command limit"},
    HEADLINK_PARAM_FIELD(max_velocity_rad_s));
  v(ParamDecl{0x09,
              "max_accel_rad_s2",
              T::float32,
              "rad/s^2",
              1e-3,
              1e5,
              {150, 120, 200, 200, 20, 20},
              false,
              false,
              "planner limit (velocity axes: ramp limit)"},
    HEADLINK_PARAM_FIELD(max_accel_rad_s2));
  v(ParamDecl{0x0A,
              "quick_stop_decel_rad_s2",
              T::float32,
              "rad/s^2",
              1e-3,
              1e5,
              {300, 300, 400, 400, 40, 60},
              false,
              false,
              "deceleration of quick stops and fault stops"},
    HEADLINK_PARAM_FIELD(quick_stop_decel_rad_s2));
  v(ParamDecl{0x0B,
              "following_error_rad",
              T::float32,
              "rad",
              1e-5,
              1e6,
              {0.05, 0.05, 0.05, 0.05, 0.05, 1e6},
              false,
              false,
              "following-error fault threshold (a velocity axis has no position loop)"},
    HEADLINK_PARAM_FIELD(following_error_rad));
  v(ParamDecl{0x0C, "effort_limit", T::float32, "duty", 0.0, 1.0, every_axis(0.9), false, false,
              "ceiling of the duty magnitude (fraction of full PWM); at least integrator_limit"},
    HEADLINK_PARAM_FIELD(effort_limit));
  v(ParamDecl{0x0D, "effort_timeout_s", T::float32, "s", 0.001, 60.0, every_axis(0.5), false, false,
              "duty at the ceiling this long trips effort_limit"},
    HEADLINK_PARAM_FIELD(effort_timeout_s));
  v(ParamDecl{0x0E,
              "encoder_jump_counts",
              T::float32,
              "counts",
              1.0,
              30000.0,
              {2000, 2000, 2000, 2000, 2000, 4000},
              false,
              false,
              "counts in one tick above which the encoder is implausible"},
    HEADLINK_PARAM_FIELD(encoder_jump_counts));
  // Cascaded loop gains.
  v(ParamDecl{0x0F, "position_kp", T::float32, "1/s", 0.0, 5000.0, every_axis(60), false, false,
              "velocity command per position error"},
    HEADLINK_PARAM_FIELD(position_kp));
  v(ParamDecl{0x10, "velocity_kp", T::float32, "duty/(rad/s)", 0.0, 100.0, every_axis(0.05), false,
              false, "duty per rad/s of velocity error"},
    HEADLINK_PARAM_FIELD(velocity_kp));
  v(ParamDecl{0x11, "velocity_ki", T::float32, "duty/rad", 0.0, 10000.0, every_axis(2.0), false,
              false, "duty per rad of integrated velocity error"},
    HEADLINK_PARAM_FIELD(velocity_ki));
  v(ParamDecl{0x12, "integrator_limit", T::float32, "duty", 0.0, 1.0, every_axis(0.5), false, false,
              "ceiling of the integrator magnitude (duty fraction); at most effort_limit"},
    HEADLINK_PARAM_FIELD(integrator_limit));
  v(ParamDecl{0x13, "velocity_ff", T::float32, "duty/(rad/s)", 0.0, 100.0, every_axis(0.0), false,
              false, "duty per rad/s of reference velocity (back-EMF)"},
    HEADLINK_PARAM_FIELD(velocity_ff));
  v(ParamDecl{0x14, "accel_ff", T::float32, "duty/(rad/s^2)", 0.0, 10.0, every_axis(0.0), false,
              false, "duty per rad/s² of reference acceleration (inertia)"},
    HEADLINK_PARAM_FIELD(accel_ff));
  v(ParamDecl{0x15, "observer_bandwidth_hz", T::float32, "Hz", 1.0, 2000.0, every_axis(300), false,
              false, "tracking-observer (PLL) bandwidth"},
    HEADLINK_PARAM_FIELD(observer_bandwidth_hz));
  // Homing.
  v(ParamDecl{0x16, "homing_method", T::uint32, "0 none, 1 index, 2 limit-, 3 limit+", 0, 3,
              every_axis(0), kIdle, false,
              "none (the position becomes homing_offset_rad), index pulse, or a limit switch"},
    HEADLINK_PARAM_FIELD(homing_method));
  v(ParamDecl{0x17, "homing_direction", T::int32, "±1", -1, 1, every_axis(-1), false, true,
              "search direction"},
    HEADLINK_PARAM_FIELD(homing_direction));
  v(ParamDecl{0x18, "homing_speed_rad_s", T::float32, "rad/s", 1e-3, 100.0, every_axis(0.3), false,
              false, "search speed"},
    HEADLINK_PARAM_FIELD(homing_speed_rad_s));
  v(ParamDecl{0x19, "homing_offset_rad", T::float32, "rad", -1e6, 1e6, every_axis(0.0), false,
              false, "joint position assigned at the homing event"},
    HEADLINK_PARAM_FIELD(homing_offset_rad));
  v(ParamDecl{0x1A, "homing_max_travel_rad", T::float32, "rad", 1e-3, 1e6, every_axis(7.0), false,
              false, "search distance before homing_failed"},
    HEADLINK_PARAM_FIELD(homing_max_travel_rad));
}

#undef HEADLINK_PARAM_FIELD

namespace detail {

struct ParamCounter {
  std::size_t n = 0;
  template <class Access>
  constexpr void operator()(const ParamDecl& /*decl*/, std::string_view /*field*/,
                            const Access& /*access*/) {
    ++n;
  }
};

template <std::size_t N>
struct ParamCollector {
  std::array<ParamSpec, N> specs{};
  std::size_t n = 0;
  template <class Access>
  constexpr void operator()(const ParamDecl& decl, std::string_view field,
                            const Access& /*access*/) {
    specs[n++] = ParamSpec{decl, field};
  }
};

template <std::size_t N, class Visit>
constexpr std::array<ParamSpec, N> collect(Visit visit) {
  ParamCollector<N> c;
  visit(c);
  return c.specs;
}

inline constexpr std::size_t kNodeParamCount = [] {
  ParamCounter c;
  node_params(c);
  return c.n;
}();
inline constexpr std::size_t kAxisParamCount = [] {
  ParamCounter c;
  axis_params(c);
  return c.n;
}();

}  // namespace detail

/// The declarations as arrays, in declaration (= id) order.
inline constexpr std::array<ParamSpec, detail::kNodeParamCount> kNodeParams =
    detail::collect<detail::kNodeParamCount>([](auto& c) { node_params(c); });
inline constexpr std::array<ParamSpec, detail::kAxisParamCount> kAxisParams =
    detail::collect<detail::kAxisParamCount>([](auto& c) { axis_params(c); });
/// Parameters on the wire: the node's, then each axis' fields.
inline constexpr std::size_t kParamCount = kNodeParams.size() + kAxisCount * kAxisParams.size();

/// One parameter on the wire: its id, the axis it belongs to (nullopt for a node parameter)
/// and its declaration.
struct Param {
  std::uint16_t id = 0;
  std::optional<AxisId> axis;
  const ParamSpec* spec = nullptr;

  [[nodiscard]] constexpr std::size_t axis_index() const {
    return axis ? static_cast<std::size_t>(*axis) : 0;
  }
  [[nodiscard]] constexpr double default_value() const { return spec->defaults[axis_index()]; }
  [[nodiscard]] constexpr std::string_view axis_name() const {
    return axis ? EnumTraits<AxisId>::kNames[axis_index()] : std::string_view{};
  }
  /// "pan.max_velocity_rad_s", or "heartbeat_timeout_s" for a node parameter.
  [[nodiscard]] constexpr Text<64> name() const {
    Text<64> t;
    if (axis) t << axis_name() << ".";
    t << spec->name;
    return t;
  }
};

[[nodiscard]] constexpr std::uint16_t axis_param_id(AxisId axis, std::uint16_t field) {
  return static_cast<std::uint16_t>(kParamAxisStride * (static_cast<std::size_t>(axis) + 1) +
                                    field);
}

/// The k-th parameter (k < kParamCount) in wire order: the node's, then pan's fields, ….
[[nodiscard]] constexpr Param param_at(std::size_t k) {
  if (k < kNodeParams.size()) return {kNodeParams[k].id, std::nullopt, &kNodeParams[k]};
  k -= kNodeParams.size();
  const auto axis = static_cast<AxisId>(k / kAxisParams.size());
  const ParamSpec& spec = kAxisParams[k % kAxisParams.size()];
  return {axis_param_id(axis, spec.id), axis, &spec};
}

/// The parameter with this id, or nullopt.
[[nodiscard]] constexpr std::optional<Param> find_param(std::uint16_t id) {
  if (id < kParamAxisStride) {
    for (const ParamSpec& s : kNodeParams) {
      if (s.id == id) return Param{id, std::nullopt, &s};
    }
    return std::nullopt;
  }
  const std::size_t axis = id / kParamAxisStride - 1;
  const std::uint16_t field = id % kParamAxisStride;
  if (axis >= kAxisCount) return std::nullopt;
  for (const ParamSpec& s : kAxisParams) {
    if (s.id == field) return Param{id, static_cast<AxisId>(axis), &s};
  }
  return std::nullopt;
}

/// The parameter with this name ("pan.max_velocity_rad_s", "heartbeat_timeout_s"), or nullopt.
[[nodiscard]] constexpr std::optional<Param> find_param(std::string_view name) {
  const std::size_t dot = name.find('.');
  if (dot == std::string_view::npos) {
    for (const ParamSpec& s : kNodeParams) {
      if (s.name == name) return Param{s.id, std::nullopt, &s};
    }
    return std::nullopt;
  }
  const std::string_view axis = name.substr(0, dot);
  const std::string_view field = name.substr(dot + 1);
  const auto& axes = EnumTraits<AxisId>::kNames;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (axes[a] != axis) continue;
    for (const ParamSpec& s : kAxisParams) {
      if (s.name == field) {
        const auto id = static_cast<AxisId>(a);
        return Param{axis_param_id(id, s.id), id, &s};
      }
    }
  }
  return std::nullopt;
}

namespace detail {
constexpr bool params_well_formed() {
  for (std::size_t i = 0; i < kNodeParams.size(); ++i) {
    const ParamSpec& s = kNodeParams[i];
    if (s.id == 0 || s.id >= kParamAxisStride) return false;
    if (i > 0 && kNodeParams[i - 1].id >= s.id) return false;  // ids ascend, so unique
  }
  for (std::size_t i = 0; i < kAxisParams.size(); ++i) {
    const ParamSpec& s = kAxisParams[i];
    if (s.id == 0 || s.id > kParamMaxField) return false;
    if (i > 0 && kAxisParams[i - 1].id >= s.id) return false;
  }
  for (std::size_t k = 0; k < kParamCount; ++k) {
    const Param p = param_at(k);
    if (!(p.spec->min <= p.default_value() && p.default_value() <= p.spec->max)) return false;
    const auto by_id = find_param(p.id);
    const auto by_name = find_param(p.name().view());
    if (!by_id || !by_name || by_id->spec != p.spec || by_name->id != p.id) return false;
  }
  return true;
}
}  // namespace detail

static_assert(detail::params_well_formed(),
              "parameter ids must ascend and be unique, defaults lie in their range, and every "
              "name and id must find its parameter");
static_assert(find_param(std::string_view{"pan.max_velocity_rad_s"})->id == 0x0108);
static_assert(find_param(std::uint16_t{0x0608})->name().view() == "drive.max_velocity_rad_s");

}  // namespace headlink
