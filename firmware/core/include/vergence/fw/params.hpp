// The typed parameter table and its store in the flash parameter sector.
//
// The parameters are declared once, in the headlink catalogue (headlink/params.hpp: ids, names,
// types, units, ranges, defaults, the configuration member each one is); this table binds them
// to ControllerConfig. Ids: node parameters 0x0001..0x00FF; axis parameters
// 0x0100·(axis + 1) + field, so pan.max_velocity_rad_s is 0x0108 and drive.max_velocity_rad_s
// 0x0608.
//
// Store layout (version 2, little-endian), at offset 0 of the sector:
//   header  u32 magic "VGPS" (0x53504756), u16 layout_version, u16 entry_count,
//           u32 boot_counter, u32 crc32 over the entries, u32 crc32 over the 16 bytes before
//   entries entry_count × { u16 id, u8 type, u8 reserved (0), u32 value bits }
// Loading is by id, so a newer firmware reads an older store (unknown ids are skipped,
// missing ones keep their defaults). Layout 1 (entries { u16 id, f32 value }, untyped) is
// migrated on load; a store from a newer layout is refused rather than misread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "headlink/params.hpp"
#include "vergence/fw/controller.hpp"
#include "vergence/fw/hal.hpp"

namespace vergence::fw {

/// boolean, int32, uint32, float32: the wire's types.
using ParamType = headlink::ParamType;

/// Why a parameter write was refused.
enum class ParamError : std::uint8_t {
  ok = 0,
  unknown_id,     ///< no parameter has this id
  wrong_type,     ///< the value's type is not the parameter's
  not_finite,     ///< NaN or infinity
  below_min,      ///< under the parameter's minimum
  above_max,      ///< over the parameter's maximum
  inconsistent,   ///< contradicts another parameter (e.g. soft_min >= soft_max)
  axis_active,    ///< structural parameter of an axis that is driving: disable it first
  storage_error,  ///< the flash could not be written or read back
};
const char* to_string(ParamError e);

/// A typed value: bits as on the wire (bool 0/1, int32 two's complement, float32 IEEE bits).
struct ParamValue {
  ParamType type = ParamType::float32;
  std::uint32_t bits = 0;

  static ParamValue from_float(float f);
  static ParamValue from_int(std::int32_t i);
  static ParamValue from_uint(std::uint32_t u);
  static ParamValue from_bool(bool b);
  /// The value as a double (exact for every type).
  double as_double() const;
};

/// Static description of one parameter.
struct ParamInfo {
  std::uint16_t id = 0;
  const char* axis = nullptr;  ///< axis name for axis parameters, nullptr for node ones
  const char* name = nullptr;  ///< field name, e.g. "max_velocity_rad_s"
  const char* unit = nullptr;  ///< "rad/s", "", ...
  ParamType type = ParamType::float32;
  double min = 0.0;
  double max = 0.0;
  /// Structural: only writable while the axis' bridge is off (changes the position scale).
  bool needs_idle = false;
  /// A sign (±1): 0 is refused.
  bool sign = false;
  std::size_t axis_index = 0;
  std::size_t binding = 0;  ///< index of its declaration in the catalogue
};

inline constexpr std::uint16_t kParamAxisStride = headlink::kParamAxisStride;

/// The table: lookup by id, and iteration over every id.
class ParamTable {
 public:
  static std::optional<ParamInfo> find(std::uint16_t id);
  /// Number of parameters, and the id of the k-th (for iteration and the store).
  static std::size_t count();
  static std::uint16_t id_at(std::size_t k);

  /// Current value of a parameter in cfg.
  static std::optional<ParamValue> get(const ControllerConfig& cfg, std::uint16_t id);
  /// Validates and writes one parameter into cfg. axis_driving: bridge state per axis.
  static ParamError set(ControllerConfig& cfg, std::uint16_t id, ParamValue value,
                        std::uint32_t axis_driving_mask = 0);
  /// Restores one parameter's default (or all with kAll).
  static ParamError reset(ControllerConfig& cfg, std::uint16_t id);
  static constexpr std::uint16_t kAll = 0xFFFF;
};

/// Outcome of loading the store.
struct ParamLoadResult {
  enum class Status : std::uint8_t {
    loaded,        ///< valid store applied
    migrated,      ///< an older layout, converted and applied
    empty,         ///< erased sector: defaults (first boot), not a fault
    corrupt,       ///< bad magic/length/CRC: defaults, raise parameter_store_corrupt
    newer_layout,  ///< written by newer firmware: defaults, raise parameter_store_corrupt
    read_error,    ///< the flash read failed: defaults, raise parameter_store_corrupt
  };
  Status status = Status::empty;
  std::uint16_t layout_version = 0;
  std::uint16_t entries = 0;
  std::uint16_t skipped = 0;  ///< entries with unknown ids, wrong types or invalid values
  std::uint32_t boot_counter = 0;
  const char* reason = "";  ///< what was wrong, for corrupt/newer_layout/read_error
  bool fault() const {
    return status == Status::corrupt || status == Status::newer_layout ||
           status == Status::read_error;
  }
};

inline constexpr std::uint32_t kParamMagic = 0x53504756;  // "VGPS"
inline constexpr std::uint16_t kParamLayoutVersion = 2;
inline constexpr std::size_t kParamHeaderBytes = 20;
inline constexpr std::size_t kParamEntryBytes = 8;
inline constexpr std::size_t kParamV1EntryBytes = 6;
inline constexpr std::size_t kParamMaxEntries = 256;

/// Parses a store image into cfg (starting from whatever cfg holds, normally the defaults).
/// Pure: the fuzz target drives it with arbitrary bytes.
ParamLoadResult parse_param_store(std::span<const std::uint8_t> image, ControllerConfig& cfg);

/// Serialises every parameter of cfg in the current layout into out; returns the size used
/// (0 if out is too small).
std::size_t serialize_param_store(const ControllerConfig& cfg, std::uint32_t boot_counter,
                                  std::span<std::uint8_t> out);

/// Reads the store from flash into cfg.
ParamLoadResult load_params(ParamFlash& flash, ControllerConfig& cfg);
/// Erases the sector and writes cfg, then reads it back to verify.
ParamError save_params(ParamFlash& flash, const ControllerConfig& cfg, std::uint32_t boot_counter);

std::uint32_t crc32(std::span<const std::uint8_t> bytes);

}  // namespace vergence::fw
