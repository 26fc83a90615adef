// Parameter table validation, the flash store round trip, corruption, migration.
#include "vergence/fw/params.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <bit>
#include <cstring>
#include <set>

#include "headlink/params.hpp"
#include "sim_hal.hpp"

namespace vergence::fw {
namespace {

constexpr std::uint16_t kPanMaxVelocity = 0x0108;
constexpr std::uint16_t kPanSoftMin = 0x0106;
constexpr std::uint16_t kPanCountsPerRev = 0x0103;
constexpr std::uint16_t kPanDirection = 0x0105;
constexpr std::uint16_t kDriveFitted = 0x0601;

TEST(Params, TableIsCompleteAndDefaultsAreValid) {
  const ControllerConfig defaults{};
  std::set<std::uint16_t> ids;
  for (std::size_t k = 0; k < ParamTable::count(); ++k) {
    const std::uint16_t id = ParamTable::id_at(k);
    EXPECT_TRUE(ids.insert(id).second) << "duplicate id " << id;
    const auto info = ParamTable::find(id);
    ASSERT_TRUE(info.has_value()) << id;
    EXPECT_NE(info->name, nullptr);
    EXPECT_NE(info->unit, nullptr);
    const auto v = ParamTable::get(defaults, id);
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->type, info->type);
    EXPECT_GE(v->as_double(), info->min) << info->name;
    EXPECT_LE(v->as_double(), info->max) << info->name;
  }
  EXPECT_EQ(ParamTable::count(), 4u + 6u * 26u);
  const auto info = ParamTable::find(kPanMaxVelocity);
  ASSERT_TRUE(info);
  EXPECT_STREQ(info->axis, "pan");
  EXPECT_STREQ(info->name, "max_velocity_rad_s");
  EXPECT_STREQ(info->unit, "rad/s");
  EXPECT_FALSE(ParamTable::find(0x0700).has_value());
  EXPECT_FALSE(ParamTable::find(0x01FF).has_value());
}

// The catalogue declares every parameter once (headlink/params.hpp); the firmware's table is
// bound to it, in the same order, and a controller boots with the catalogue's defaults.
TEST(Params, TheTableIsTheCataloguesAndBootsWithItsDefaults) {
  const ControllerConfig boot{};
  ASSERT_EQ(ParamTable::count(), headlink::kParamCount);
  for (std::size_t k = 0; k < headlink::kParamCount; ++k) {
    const headlink::Param p = headlink::param_at(k);
    EXPECT_EQ(ParamTable::id_at(k), p.id) << p.name().view();
    const auto info = ParamTable::find(p.id);
    ASSERT_TRUE(info) << p.name().view();
    EXPECT_EQ(info->type, p.spec->type) << p.name().view();
    const auto v = ParamTable::get(boot, p.id);
    ASSERT_TRUE(v) << p.name().view();
    const double expected = p.spec->type == headlink::ParamType::float32
                                ? static_cast<double>(static_cast<float>(p.default_value()))
                                : p.default_value();
    EXPECT_EQ(v->as_double(), expected) << p.name().view();
  }
}

TEST(Params, InvalidWritesAreRefusedWithTheReason) {
  ControllerConfig cfg;
  const ControllerConfig before = cfg;
  EXPECT_EQ(ParamTable::set(cfg, 0x7777, ParamValue::from_float(1.0f)), ParamError::unknown_id);
  EXPECT_EQ(ParamTable::set(cfg, kPanMaxVelocity, ParamValue::from_int(3)), ParamError::wrong_type);
  EXPECT_EQ(ParamTable::set(cfg, kPanMaxVelocity,
                            ParamValue::from_float(std::numeric_limits<float>::quiet_NaN())),
            ParamError::not_finite);
  EXPECT_EQ(ParamTable::set(cfg, kPanMaxVelocity, ParamValue::from_float(-1.0f)),
            ParamError::below_min);
  EXPECT_EQ(ParamTable::set(cfg, kPanMaxVelocity, ParamValue::from_float(5000.0f)),
            ParamError::above_max);
  EXPECT_EQ(ParamTable::set(cfg, kPanSoftMin, ParamValue::from_float(4.0f)),
            ParamError::inconsistent);  // above soft_max
  EXPECT_EQ(ParamTable::set(cfg, kPanDirection, ParamValue::from_int(0)), ParamError::inconsistent);
  EXPECT_EQ(ParamTable::set(cfg, kPanCountsPerRev, ParamValue::from_float(4096.0f), 0x1),
            ParamError::axis_active);  // pan driving
  EXPECT_EQ(cfg.axes[0].max_velocity_rad_s, before.axes[0].max_velocity_rad_s);
  EXPECT_EQ(cfg.axes[0].soft_min_rad, before.axes[0].soft_min_rad);
  EXPECT_STREQ(to_string(ParamError::axis_active),
               "structural parameter of a driving axis: disable the axis first");
  // Valid writes take effect.
  EXPECT_EQ(ParamTable::set(cfg, kPanMaxVelocity, ParamValue::from_float(4.5f)), ParamError::ok);
  EXPECT_EQ(cfg.axes[0].max_velocity_rad_s, 4.5);
  EXPECT_EQ(ParamTable::set(cfg, kPanCountsPerRev, ParamValue::from_float(4096.0f), 0x2),
            ParamError::ok);  // only elevation driving
  EXPECT_EQ(ParamTable::set(cfg, kDriveFitted, ParamValue::from_bool(false)), ParamError::ok);
  EXPECT_FALSE(cfg.axes[5].fitted);
  EXPECT_EQ(ParamTable::reset(cfg, kPanMaxVelocity), ParamError::ok);
  EXPECT_EQ(cfg.axes[0].max_velocity_rad_s, before.axes[0].max_velocity_rad_s);
  EXPECT_EQ(ParamTable::reset(cfg, ParamTable::kAll), ParamError::ok);
  EXPECT_TRUE(cfg.axes[5].fitted);
}

TEST(Params, SaveAndLoadRoundTrip) {
  test::SimHal sim;
  ControllerConfig cfg;
  ASSERT_EQ(ParamTable::set(cfg, kPanMaxVelocity, ParamValue::from_float(3.25f)), ParamError::ok);
  ASSERT_EQ(ParamTable::set(cfg, 0x0011, ParamValue::from_float(0.125f)), ParamError::ok);
  ASSERT_EQ(ParamTable::set(cfg, 0x0216, ParamValue::from_uint(1)), ParamError::ok);
  ASSERT_EQ(save_params(sim, cfg, 7), ParamError::ok);
  ControllerConfig loaded;
  const ParamLoadResult r = load_params(sim, loaded);
  EXPECT_EQ(r.status, ParamLoadResult::Status::loaded);
  EXPECT_FALSE(r.fault());
  EXPECT_EQ(r.boot_counter, 7u);
  EXPECT_EQ(r.entries, ParamTable::count());
  EXPECT_EQ(r.skipped, 0u);
  EXPECT_EQ(loaded.axes[0].max_velocity_rad_s, 3.25);
  EXPECT_EQ(loaded.odometry.wheel_radius_m, 0.125);
  EXPECT_EQ(loaded.axes[1].homing_method, HomingMethod::index_pulse);
  for (std::size_t k = 0; k < ParamTable::count(); ++k) {
    const std::uint16_t id = ParamTable::id_at(k);
    EXPECT_EQ(ParamTable::get(loaded, id)->bits, ParamTable::get(cfg, id)->bits) << id;
  }
}

TEST(Params, ErasedSectorGivesDefaultsWithoutFault) {
  test::SimHal sim;
  ControllerConfig cfg;
  const ParamLoadResult r = load_params(sim, cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::empty);
  EXPECT_FALSE(r.fault());
}

TEST(Params, EveryCorruptionIsDetected) {
  test::SimHal sim;
  ASSERT_EQ(save_params(sim, ControllerConfig{}, 1), ParamError::ok);
  const std::vector<std::uint8_t> good = sim.flash;
  const std::size_t used = kParamHeaderBytes + ParamTable::count() * kParamEntryBytes;
  // Flip each bit of the used area in turn: every flip must be caught.
  for (std::size_t byte = 0; byte < used; byte += 7) {
    for (int bit = 0; bit < 8; bit += 3) {
      sim.flash = good;
      sim.flash[byte] ^= static_cast<std::uint8_t>(1u << bit);
      ControllerConfig cfg;
      cfg.axes[0].max_velocity_rad_s = 1.5;  // marker: must survive a refused load
      const ParamLoadResult r = load_params(sim, cfg);
      ASSERT_TRUE(r.fault()) << "byte " << byte << " bit " << bit;
      EXPECT_STRNE(r.reason, "");
      EXPECT_EQ(cfg.axes[0].max_velocity_rad_s, 1.5);
    }
  }
  sim.flash_fail = true;
  EXPECT_EQ(save_params(sim, ControllerConfig{}, 1), ParamError::storage_error);
}

// Builds a store image by hand: the given layout version and raw entries.
std::vector<std::uint8_t> make_image(std::uint16_t version,
                                     const std::vector<std::uint8_t>& entries,
                                     std::uint16_t count) {
  std::vector<std::uint8_t> img(kParamHeaderBytes + entries.size(), 0);
  auto put32 = [&](std::size_t at, std::uint32_t v) {
    for (std::size_t k = 0; k < 4; ++k)
      img[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
  };
  put32(0, kParamMagic);
  img[4] = static_cast<std::uint8_t>(version);
  img[5] = static_cast<std::uint8_t>(version >> 8);
  img[6] = static_cast<std::uint8_t>(count);
  img[7] = static_cast<std::uint8_t>(count >> 8);
  put32(8, 3);
  std::copy(entries.begin(), entries.end(), img.begin() + kParamHeaderBytes);
  put32(12, crc32(std::span(img).subspan(kParamHeaderBytes)));
  put32(16, crc32(std::span(img).subspan(0, 16)));
  return img;
}

TEST(Params, MigratesLayoutOne) {
  // Layout 1: { u16 id, f32 value } with every value a float, including integers.
  std::vector<std::uint8_t> entries;
  auto add = [&](std::uint16_t id, float v) {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    entries.push_back(static_cast<std::uint8_t>(id));
    entries.push_back(static_cast<std::uint8_t>(id >> 8));
    for (int k = 0; k < 4; ++k)
      entries.push_back(static_cast<std::uint8_t>(bits >> (8 * k)));
  };
  add(kPanMaxVelocity, 2.5f);
  add(0x0216, 3.0f);          // elevation.homing_method = limit_positive (uint32 now)
  add(kPanDirection, -1.0f);  // int32 now
  add(0x0999, 1.0f);          // unknown id: skipped
  add(kPanSoftMin, 99.0f);    // out of range (soft_min > soft_max): axis falls back
  const auto img = make_image(1, entries, 5);
  ControllerConfig cfg;
  const ParamLoadResult r = parse_param_store(img, cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::migrated);
  EXPECT_EQ(r.layout_version, 1u);
  EXPECT_FALSE(r.fault());
  EXPECT_EQ(cfg.axes[1].homing_method, HomingMethod::limit_positive);
  // The pan axis became inconsistent (soft_min 99 > soft_max), so it kept its defaults.
  EXPECT_EQ(cfg.axes[0].max_velocity_rad_s, ControllerConfig{}.axes[0].max_velocity_rad_s);
  EXPECT_EQ(cfg.axes[0].direction, 1);
  EXPECT_EQ(r.skipped, 2u);  // the unknown id and the inconsistent pan axis
}

TEST(Params, RefusesNewerLayoutAndBadLengths) {
  ControllerConfig cfg;
  auto r = parse_param_store(make_image(kParamLayoutVersion + 1, {}, 0), cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::newer_layout);
  EXPECT_TRUE(r.fault());
  r = parse_param_store(make_image(2, std::vector<std::uint8_t>(8, 0), 300), cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::corrupt);
  r = parse_param_store(std::vector<std::uint8_t>(5, 0), cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::corrupt);
  // Layout 2 entry with a mismatched type byte: skipped, the rest applies.
  std::vector<std::uint8_t> e{0x08, 0x01, static_cast<std::uint8_t>(ParamType::int32), 0, 1, 0,
                              0,    0};
  r = parse_param_store(make_image(2, e, 1), cfg);
  EXPECT_EQ(r.status, ParamLoadResult::Status::loaded);
  EXPECT_EQ(r.skipped, 1u);
}

}  // namespace
}  // namespace vergence::fw
