// Parameter table, validation and the flash store. See params.hpp for the ids and layout.
#include "vergence/fw/params.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "headlink/crc.hpp"

namespace vergence::fw {
namespace {

constexpr std::array<const char*, kAxisCount> kAxisNames{
    "pan", "elevation", "vergence_left", "vergence_right", "steering", "drive"};

struct FieldDef {
  std::uint8_t field;
  const char* name;
  const char* unit;
  ParamType type;
  double min, max;
  bool needs_idle;
  double (*get)(const AxisConfig&);
  void (*set)(AxisConfig&, double);
};

#define VG_AXIS_F(id, member, unit, lo, hi, idle)                          \
  FieldDef {                                                               \
    id, #member, unit, ParamType::float32, lo, hi, idle,                   \
        [](const AxisConfig& a) { return static_cast<double>(a.member); }, \
        [](AxisConfig& a, double v) { a.member = v; }                      \
  }

// Axis fields. Ranges are what the loop and the planner can use safely, not what a
// particular robot needs.
const std::array<FieldDef, 26> kAxisFields{{
    FieldDef{0x01, "fitted", "", ParamType::boolean, 0, 1, true,
             [](const AxisConfig& a) { return a.fitted ? 1.0 : 0.0; },
             [](AxisConfig& a, double v) { a.fitted = v != 0.0; }},
    FieldDef{0x02, "kind", "0 position, 1 velocity", ParamType::uint32, 0, 1, true,
             [](const AxisConfig& a) { return static_cast<double>(a.kind); },
             [](AxisConfig& a, double v) { a.kind = static_cast<AxisKind>(static_cast<int>(v)); }},
    VG_AXIS_F(0x03, counts_per_rev, "counts", 4.0, 1048576.0, true),
    VG_AXIS_F(0x04, gear_ratio, "", 0.01, 10000.0, true),
    FieldDef{0x05, "direction", "±1", ParamType::int32, -1, 1, true,
             [](const AxisConfig& a) { return static_cast<double>(a.direction); },
             [](AxisConfig& a, double v) { a.direction = v < 0.0 ? -1 : 1; }},
    VG_AXIS_F(0x06, soft_min_rad, "rad", -1e9, 1e9, false),
    VG_AXIS_F(0x07, soft_max_rad, "rad", -1e9, 1e9, false),
    VG_AXIS_F(0x08, max_velocity_rad_s, "rad/s", 1e-3, 1000.0, false),
    VG_AXIS_F(0x09, max_accel_rad_s2, "rad/s^2", 1e-3, 1e5, false),
    VG_AXIS_F(0x0A, quick_stop_decel_rad_s2, "rad/s^2", 1e-3, 1e5, false),
    VG_AXIS_F(0x0B, following_error_rad, "rad", 1e-5, 1e6, false),
    VG_AXIS_F(0x0C, effort_limit, "duty", 0.0, 1.0, false),
    VG_AXIS_F(0x0D, effort_timeout_s, "s", 0.001, 60.0, false),
    VG_AXIS_F(0x0E, encoder_jump_counts, "counts", 1.0, 30000.0, false),
    VG_AXIS_F(0x0F, position_kp, "1/s", 0.0, 5000.0, false),
    VG_AXIS_F(0x10, velocity_kp, "duty/(rad/s)", 0.0, 100.0, false),
    VG_AXIS_F(0x11, velocity_ki, "duty/rad", 0.0, 10000.0, false),
    VG_AXIS_F(0x12, integrator_limit, "duty", 0.0, 1.0, false),
    VG_AXIS_F(0x13, velocity_ff, "duty/(rad/s)", 0.0, 100.0, false),
    VG_AXIS_F(0x14, accel_ff, "duty/(rad/s^2)", 0.0, 10.0, false),
    VG_AXIS_F(0x15, observer_bandwidth_hz, "Hz", 1.0, 2000.0, false),
    FieldDef{0x16, "homing_method", "0 none, 1 index, 2 limit-, 3 limit+", ParamType::uint32, 0, 3,
             true, [](const AxisConfig& a) { return static_cast<double>(a.homing_method); },
             [](AxisConfig& a, double v) {
               a.homing_method = static_cast<HomingMethod>(static_cast<int>(v));
             }},
    FieldDef{0x17, "homing_direction", "±1", ParamType::int32, -1, 1, false,
             [](const AxisConfig& a) { return static_cast<double>(a.homing_direction); },
             [](AxisConfig& a, double v) { a.homing_direction = v < 0.0 ? -1 : 1; }},
    VG_AXIS_F(0x18, homing_speed_rad_s, "rad/s", 1e-3, 100.0, false),
    VG_AXIS_F(0x19, homing_offset_rad, "rad", -1e6, 1e6, false),
    VG_AXIS_F(0x1A, homing_max_travel_rad, "rad", 1e-3, 1e6, false),
}};
#undef VG_AXIS_F

struct NodeDef {
  std::uint16_t id;
  const char* name;
  const char* unit;
  ParamType type;
  double min, max;
  double (*get)(const ControllerConfig&);
  void (*set)(ControllerConfig&, double);
};

const std::array<NodeDef, 4> kNodeParams{{
    {0x0001, "heartbeat_timeout_s", "s", ParamType::float32, 0.01, 10.0,
     [](const ControllerConfig& c) { return c.heartbeat_timeout_s; },
     [](ControllerConfig& c, double v) { c.heartbeat_timeout_s = v; }},
    {0x0010, "wheelbase_m", "m", ParamType::float32, 0.05, 10.0,
     [](const ControllerConfig& c) { return c.odometry.wheelbase_m; },
     [](ControllerConfig& c, double v) { c.odometry.wheelbase_m = v; }},
    {0x0011, "wheel_radius_m", "m", ParamType::float32, 0.005, 2.0,
     [](const ControllerConfig& c) { return c.odometry.wheel_radius_m; },
     [](ControllerConfig& c, double v) { c.odometry.wheel_radius_m = v; }},
    {0x0012, "max_steering_rad", "rad", ParamType::float32, 0.01, 1.0471975511965976,
     [](const ControllerConfig& c) { return c.odometry.max_steering_rad; },
     [](ControllerConfig& c, double v) { c.odometry.max_steering_rad = v; }},
}};

// Node-parameter adapters (captureless lambdas cannot see the NodeDef, so index by id).
const NodeDef* find_node(std::uint16_t id) {
  for (const NodeDef& n : kNodeParams) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}
void write_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}
void write_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

// Encodes a double as a value of the given type.
ParamValue encode(ParamType type, double v) {
  switch (type) {
    case ParamType::boolean:
      return ParamValue::from_bool(v != 0.0);
    case ParamType::int32:
      return ParamValue::from_int(static_cast<std::int32_t>(v));
    case ParamType::uint32:
      return ParamValue::from_uint(static_cast<std::uint32_t>(v));
    case ParamType::float32:
      break;
  }
  return ParamValue::from_float(static_cast<float>(v));
}

// Cross-parameter rules, checked on a candidate configuration.
bool consistent(const AxisConfig& a) {
  return a.soft_min_rad < a.soft_max_rad && a.integrator_limit <= a.effort_limit;
}

// Scratch for serialising (the store is at most this big).
constexpr std::size_t kStoreBytes = kParamHeaderBytes + kParamMaxEntries * kParamEntryBytes;

}  // namespace

const char* to_string(ParamError e) {
  switch (e) {
    case ParamError::ok:
      return "ok";
    case ParamError::unknown_id:
      return "no parameter with this id";
    case ParamError::wrong_type:
      return "value type differs from the parameter's type";
    case ParamError::not_finite:
      return "value is NaN or infinite";
    case ParamError::below_min:
      return "value below the parameter's minimum";
    case ParamError::above_max:
      return "value above the parameter's maximum";
    case ParamError::inconsistent:
      return "contradicts another parameter (soft_min < soft_max, integrator <= effort limit)";
    case ParamError::axis_active:
      return "structural parameter of a driving axis: disable the axis first";
    case ParamError::storage_error:
      return "parameter sector could not be written or verified";
  }
  return "unknown";
}

ParamValue ParamValue::from_float(float f) {
  return ParamValue{ParamType::float32, std::bit_cast<std::uint32_t>(f)};
}
ParamValue ParamValue::from_int(std::int32_t i) {
  return ParamValue{ParamType::int32, static_cast<std::uint32_t>(i)};
}
ParamValue ParamValue::from_uint(std::uint32_t u) {
  return ParamValue{ParamType::uint32, u};
}
ParamValue ParamValue::from_bool(bool b) {
  return ParamValue{ParamType::boolean, b ? 1u : 0u};
}

double ParamValue::as_double() const {
  switch (type) {
    case ParamType::boolean:
      return bits != 0 ? 1.0 : 0.0;
    case ParamType::int32:
      return static_cast<double>(static_cast<std::int32_t>(bits));
    case ParamType::uint32:
      return static_cast<double>(bits);
    case ParamType::float32:
      break;
  }
  return static_cast<double>(std::bit_cast<float>(bits));
}

std::size_t ParamTable::count() {
  return kNodeParams.size() + kAxisCount * kAxisFields.size();
}

std::uint16_t ParamTable::id_at(std::size_t k) {
  if (k < kNodeParams.size()) return kNodeParams[k].id;
  k -= kNodeParams.size();
  const std::size_t axis = k / kAxisFields.size();
  const std::size_t field = k % kAxisFields.size();
  return static_cast<std::uint16_t>(kParamAxisStride * (axis + 1) + kAxisFields[field].field);
}

std::optional<ParamInfo> ParamTable::find(std::uint16_t id) {
  if (id < kParamAxisStride) {
    const NodeDef* n = find_node(id);
    if (n == nullptr) return std::nullopt;
    ParamInfo info;
    info.id = id;
    info.name = n->name;
    info.unit = n->unit;
    info.type = n->type;
    info.min = n->min;
    info.max = n->max;
    return info;
  }
  const std::size_t axis = id / kParamAxisStride - 1;
  const std::uint8_t field = static_cast<std::uint8_t>(id & 0xff);
  if (axis >= kAxisCount) return std::nullopt;
  for (const FieldDef& f : kAxisFields) {
    if (f.field != field) continue;
    ParamInfo info;
    info.id = id;
    info.axis = kAxisNames[axis];
    info.name = f.name;
    info.unit = f.unit;
    info.type = f.type;
    info.min = f.min;
    info.max = f.max;
    info.needs_idle = f.needs_idle;
    info.axis_index = axis;
    return info;
  }
  return std::nullopt;
}

namespace {
const FieldDef* find_field(std::uint16_t id) {
  const std::uint8_t field = static_cast<std::uint8_t>(id & 0xff);
  for (const FieldDef& f : kAxisFields) {
    if (f.field == field) return &f;
  }
  return nullptr;
}
double get_raw(const ControllerConfig& cfg, const ParamInfo& info) {
  if (info.axis == nullptr) return find_node(info.id)->get(cfg);
  return find_field(info.id)->get(cfg.axes[info.axis_index]);
}
void set_raw(ControllerConfig& cfg, const ParamInfo& info, double v) {
  if (info.axis == nullptr) {
    find_node(info.id)->set(cfg, v);
  } else {
    find_field(info.id)->set(cfg.axes[info.axis_index], v);
  }
}
}  // namespace

std::optional<ParamValue> ParamTable::get(const ControllerConfig& cfg, std::uint16_t id) {
  const auto info = find(id);
  if (!info) return std::nullopt;
  return encode(info->type, get_raw(cfg, *info));
}

ParamError ParamTable::set(ControllerConfig& cfg, std::uint16_t id, ParamValue value,
                           std::uint32_t axis_driving_mask) {
  const auto info = find(id);
  if (!info) return ParamError::unknown_id;
  if (value.type != info->type) return ParamError::wrong_type;
  const double v = value.as_double();
  if (!std::isfinite(v)) return ParamError::not_finite;
  if (v < info->min) return ParamError::below_min;
  if (v > info->max) return ParamError::above_max;
  if (info->type == ParamType::int32 && info->min == -1 && info->max == 1 && v == 0.0) {
    return ParamError::inconsistent;  // a direction must be +1 or -1
  }
  if (info->axis != nullptr && info->needs_idle &&
      (axis_driving_mask & (1u << info->axis_index)) != 0) {
    return ParamError::axis_active;
  }
  ControllerConfig candidate = cfg;
  set_raw(candidate, *info, v);
  if (info->axis != nullptr && !consistent(candidate.axes[info->axis_index])) {
    return ParamError::inconsistent;
  }
  cfg = candidate;
  return ParamError::ok;
}

ParamError ParamTable::reset(ControllerConfig& cfg, std::uint16_t id) {
  const ControllerConfig defaults{};
  if (id == kAll) {
    cfg = defaults;
    return ParamError::ok;
  }
  const auto info = find(id);
  if (!info) return ParamError::unknown_id;
  ControllerConfig candidate = cfg;
  set_raw(candidate, *info, get_raw(defaults, *info));
  if (info->axis != nullptr && !consistent(candidate.axes[info->axis_index])) {
    return ParamError::inconsistent;
  }
  cfg = candidate;
  return ParamError::ok;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  return headlink::crc32(bytes);
}

ParamLoadResult parse_param_store(std::span<const std::uint8_t> image, ControllerConfig& cfg) {
  ParamLoadResult r;
  if (image.size() < kParamHeaderBytes) {
    r.status = ParamLoadResult::Status::corrupt;
    r.reason = "parameter sector smaller than the store header";
    return r;
  }
  const std::uint8_t* h = image.data();
  const std::uint32_t magic = read_u32(h);
  if (magic == 0xffffffffu) {
    bool erased = true;
    for (std::size_t k = 0; k < kParamHeaderBytes; ++k)
      erased = erased && h[k] == 0xff;
    if (erased) {
      r.status = ParamLoadResult::Status::empty;
      return r;
    }
  }
  if (magic != kParamMagic) {
    r.status = ParamLoadResult::Status::corrupt;
    r.reason = "bad magic (expected \"VGPS\")";
    return r;
  }
  if (crc32(image.subspan(0, 16)) != read_u32(h + 16)) {
    r.status = ParamLoadResult::Status::corrupt;
    r.reason = "header CRC mismatch";
    return r;
  }
  r.layout_version = read_u16(h + 4);
  r.entries = read_u16(h + 6);
  r.boot_counter = read_u32(h + 8);
  if (r.layout_version == 0 || r.layout_version > kParamLayoutVersion) {
    r.status = r.layout_version == 0 ? ParamLoadResult::Status::corrupt
                                     : ParamLoadResult::Status::newer_layout;
    r.reason =
        r.layout_version == 0 ? "layout version 0" : "store written by a newer firmware layout";
    return r;
  }
  const std::size_t entry_bytes = r.layout_version == 1 ? kParamV1EntryBytes : kParamEntryBytes;
  if (r.entries > kParamMaxEntries ||
      static_cast<std::size_t>(r.entries) * entry_bytes > image.size() - kParamHeaderBytes) {
    r.status = ParamLoadResult::Status::corrupt;
    r.reason = "entry count exceeds the sector";
    return r;
  }
  const auto payload = image.subspan(kParamHeaderBytes, r.entries * entry_bytes);
  if (crc32(payload) != read_u32(h + 12)) {
    r.status = ParamLoadResult::Status::corrupt;
    r.reason = "entry CRC mismatch";
    return r;
  }
  // Apply entry by entry onto the defaults already in cfg. Cross-parameter rules are checked
  // on the whole axis afterwards: entries may arrive in any order.
  ControllerConfig candidate = cfg;
  for (std::size_t k = 0; k < r.entries; ++k) {
    const std::uint8_t* e = payload.data() + k * entry_bytes;
    const std::uint16_t id = read_u16(e);
    const auto info = ParamTable::find(id);
    if (!info) {
      ++r.skipped;
      continue;
    }
    double v = 0.0;
    if (r.layout_version == 1) {
      // Layout 1 stored every value as a float32; convert to the parameter's type.
      v = static_cast<double>(std::bit_cast<float>(read_u32(e + 2)));
      if (info->type != ParamType::float32) v = std::round(v);
    } else {
      const ParamValue pv{static_cast<ParamType>(e[2]), read_u32(e + 4)};
      if (pv.type != info->type || e[3] != 0) {
        ++r.skipped;
        continue;
      }
      v = pv.as_double();
    }
    if (!std::isfinite(v) || v < info->min || v > info->max) {
      ++r.skipped;
      continue;
    }
    set_raw(candidate, *info, v);
  }
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (!consistent(candidate.axes[i])) {
      candidate.axes[i] = cfg.axes[i];  // the whole axis falls back to its defaults
      ++r.skipped;
    }
  }
  cfg = candidate;
  r.status = r.layout_version == kParamLayoutVersion ? ParamLoadResult::Status::loaded
                                                     : ParamLoadResult::Status::migrated;
  return r;
}

std::size_t serialize_param_store(const ControllerConfig& cfg, std::uint32_t boot_counter,
                                  std::span<std::uint8_t> out) {
  const std::size_t n = ParamTable::count();
  const std::size_t size = kParamHeaderBytes + n * kParamEntryBytes;
  if (out.size() < size || n > kParamMaxEntries) return 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint16_t id = ParamTable::id_at(k);
    const ParamValue v = *ParamTable::get(cfg, id);
    std::uint8_t* e = out.data() + kParamHeaderBytes + k * kParamEntryBytes;
    write_u16(e, id);
    e[2] = static_cast<std::uint8_t>(v.type);
    e[3] = 0;
    write_u32(e + 4, v.bits);
  }
  std::uint8_t* h = out.data();
  write_u32(h, kParamMagic);
  write_u16(h + 4, kParamLayoutVersion);
  write_u16(h + 6, static_cast<std::uint16_t>(n));
  write_u32(h + 8, boot_counter);
  write_u32(h + 12, crc32(out.subspan(kParamHeaderBytes, n * kParamEntryBytes)));
  write_u32(h + 16, crc32(out.subspan(0, 16)));
  return size;
}

ParamLoadResult load_params(ParamFlash& flash, ControllerConfig& cfg) {
  static std::array<std::uint8_t, kStoreBytes> buffer;  // main loop only
  const std::size_t n = std::min(buffer.size(), flash.size_bytes());
  if (!flash.read(0, std::span(buffer.data(), n))) {
    ParamLoadResult r;
    r.status = ParamLoadResult::Status::read_error;
    r.reason = "parameter sector read failed";
    return r;
  }
  return parse_param_store(std::span<const std::uint8_t>(buffer.data(), n), cfg);
}

ParamError save_params(ParamFlash& flash, const ControllerConfig& cfg, std::uint32_t boot_counter) {
  static std::array<std::uint8_t, kStoreBytes> buffer;  // main loop only
  static std::array<std::uint8_t, kStoreBytes> readback;
  const std::size_t n = serialize_param_store(cfg, boot_counter, buffer);
  if (n == 0 || n > flash.size_bytes()) return ParamError::storage_error;
  if (!flash.erase() || !flash.write(0, std::span<const std::uint8_t>(buffer.data(), n))) {
    return ParamError::storage_error;
  }
  if (!flash.read(0, std::span(readback.data(), n)) ||
      std::memcmp(readback.data(), buffer.data(), n) != 0) {
    return ParamError::storage_error;
  }
  return ParamError::ok;
}

}  // namespace vergence::fw
