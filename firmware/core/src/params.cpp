// The parameter table bound to the catalogue (headlink/params.hpp), validation and the flash
// store. See params.hpp for the store layout.
#include "vergence/fw/params.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "headlink/crc.hpp"
#include "headlink/params.hpp"

namespace vergence::fw {
namespace {

// ---- binding of the catalogue (headlink/params.hpp) to the configuration -------------------

// A configuration member as a parameter value, by the member's type: bool 0/1, an enum or an
// int as its number, a double as it is.
template <class T>
double to_value(const T& member) {
  if constexpr (std::is_same_v<T, bool>) {
    return member ? 1.0 : 0.0;
  } else {
    return static_cast<double>(member);
  }
}
template <class T>
void from_value(T& member, double v, bool sign) {
  if constexpr (std::is_same_v<T, bool>) {
    member = v != 0.0;
  } else if constexpr (std::is_enum_v<T>) {
    member = static_cast<T>(static_cast<int>(v));
  } else if constexpr (std::is_integral_v<T>) {
    member = sign ? (v < 0.0 ? -1 : 1) : static_cast<T>(v);
  } else {
    member = v;
  }
}

// get/set of one parameter on the struct that holds it (ControllerConfig for a node
// parameter, AxisConfig for an axis one).
template <class Config>
struct Binding {
  double (*get)(const Config&);
  void (*set)(Config&, double);
};

template <class Config, class Access, bool kSign>
constexpr Binding<Config> bind() {
  return {[](const Config& c) { return to_value(Access{}(c)); },
          [](Config& c, double v) { from_value(Access{}(c), v, kSign); }};
}

template <class Config, std::size_t N>
struct Binder {
  std::array<Binding<Config>, N> out{};
  std::size_t n = 0;
  template <class Access>
  constexpr void operator()(const headlink::ParamDecl& decl, std::string_view /*field*/,
                            const Access& /*access*/) {
    out[n++] = decl.sign ? bind<Config, Access, true>() : bind<Config, Access, false>();
  }
};

constexpr auto kNodeBindings = [] {
  Binder<ControllerConfig, headlink::kNodeParams.size()> b;
  headlink::node_params(b);
  return b.out;
}();
constexpr auto kAxisBindings = [] {
  Binder<AxisConfig, headlink::kAxisParams.size()> b;
  headlink::axis_params(b);
  return b.out;
}();

// Index of a parameter's declaration in kNodeParams or kAxisParams (and so in the bindings).
std::size_t spec_index(const headlink::Param& p) {
  const headlink::ParamSpec* first =
      p.axis ? headlink::kAxisParams.data() : headlink::kNodeParams.data();
  return static_cast<std::size_t>(p.spec - first);
}

ParamInfo info_of(const headlink::Param& p) {
  ParamInfo info;
  info.id = p.id;
  info.axis = p.axis ? p.axis_name().data() : nullptr;
  info.name = p.spec->name.data();
  info.unit = p.spec->unit.data();
  info.type = p.spec->type;
  info.min = p.spec->min;
  info.max = p.spec->max;
  info.needs_idle = p.spec->needs_idle;
  info.sign = p.spec->sign;
  info.axis_index = p.axis_index();
  info.binding = spec_index(p);
  return info;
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

std::array<AxisConfig, kAxisCount> default_axis_configs() {
  std::array<AxisConfig, kAxisCount> axes{};
  for (std::size_t k = headlink::kNodeParams.size(); k < headlink::kParamCount; ++k) {
    const headlink::Param p = headlink::param_at(k);
    kAxisBindings[spec_index(p)].set(axes[p.axis_index()], p.default_value());
  }
  return axes;
}

std::size_t ParamTable::count() {
  return headlink::kParamCount;
}

std::uint16_t ParamTable::id_at(std::size_t k) {
  return headlink::param_at(k).id;
}

std::optional<ParamInfo> ParamTable::find(std::uint16_t id) {
  const auto p = headlink::find_param(id);
  if (!p) return std::nullopt;
  return info_of(*p);
}

namespace {
double get_raw(const ControllerConfig& cfg, const ParamInfo& info) {
  if (info.axis == nullptr) return kNodeBindings[info.binding].get(cfg);
  return kAxisBindings[info.binding].get(cfg.axes[info.axis_index]);
}
void set_raw(ControllerConfig& cfg, const ParamInfo& info, double v) {
  if (info.axis == nullptr) {
    kNodeBindings[info.binding].set(cfg, v);
  } else {
    kAxisBindings[info.binding].set(cfg.axes[info.axis_index], v);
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
  if (info->sign && v == 0.0) return ParamError::inconsistent;  // a sign is +1 or -1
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
