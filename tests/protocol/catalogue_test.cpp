// The wire catalogue's own vocabularies (headlink/params.hpp, faults.hpp, units.hpp): what the
// firmware, the host and the docs all take from them. The structural rules (ids ascend, every
// default in range, every name and id found) are static_asserts in the headers; these tests
// hold the behaviour the users of the lists rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "headlink/faults.hpp"
#include "headlink/params.hpp"
#include "headlink/units.hpp"

namespace {

using namespace headlink;

TEST(ParamCatalogue, EveryParameterHasOneIdAndOneNameOnTheWire) {
  EXPECT_EQ(kParamCount, 4U + 6U * 26U);
  std::set<std::uint16_t> ids;
  std::set<std::string> names;
  for (std::size_t k = 0; k < kParamCount; ++k) {
    const Param p = param_at(k);
    EXPECT_TRUE(ids.insert(p.id).second) << "id " << p.id << " twice";
    EXPECT_TRUE(names.insert(std::string{p.name().view()}).second) << p.name().view();
  }
  // The layout the ids have always had (docs/protocol.md): axis a's field f at 0x100·(a+1) + f.
  EXPECT_EQ(find_param(std::string_view{"heartbeat_timeout_s"})->id, 0x0001);
  EXPECT_EQ(find_param(std::string_view{"pan.fitted"})->id, 0x0101);
  EXPECT_EQ(find_param(std::string_view{"pan.max_velocity_rad_s"})->id, 0x0108);
  EXPECT_EQ(find_param(std::string_view{"drive.max_velocity_rad_s"})->id, 0x0608);
  EXPECT_EQ(find_param(std::string_view{"steering.homing_max_travel_rad"})->id, 0x051A);
  const auto pan_velocity = find_param(std::uint16_t{0x0108});
  ASSERT_TRUE(pan_velocity);
  EXPECT_EQ(pan_velocity->name().view(), "pan.max_velocity_rad_s");
  EXPECT_EQ(pan_velocity->spec->unit, "rad/s");
  EXPECT_EQ(pan_velocity->default_value(), 8.0);
  EXPECT_EQ(find_param(std::uint16_t{0x0608})->default_value(), 30.0);  // per-axis defaults
}

TEST(ParamCatalogue, NamesAndIdsItDoesNotDeclareAreNotFound) {
  for (const char* name :
       {"", ".", "pan.", ".fitted", "pan.max_velocity", "tilt.fitted", "max_velocity_rad_s",
        "pan.max_velocity_rad_s.x", "PAN.fitted", "heartbeat_timeout_s "})
    EXPECT_FALSE(find_param(std::string_view{name})) << "'" << name << "'";
  for (const unsigned id : {0x0000U, 0x0002U, 0x00FFU, 0x0100U, 0x011BU, 0x013FU, 0x0700U, 0xFFFFU})
    EXPECT_FALSE(find_param(static_cast<std::uint16_t>(id))) << id;
}

TEST(FaultCatalogue, EachCauseIsReportedAsItsCodeAndClearedByIt) {
  for (const FaultCause& c : kFaultCauses) {
    const std::uint32_t bit = bit_of(c.fault);
    EXPECT_EQ(find_fault_cause(bit), &c);
    EXPECT_EQ(fault_code_of(bit), c.code) << c.name;
    // FaultClear with the code a cause is reported as clears that cause.
    EXPECT_NE(fault_mask_of(static_cast<std::uint16_t>(c.code)) & bit, 0U) << c.name;
    EXPECT_EQ(axis_fault_bits_of(bit, /*homed=*/true), c.axis_bits) << c.name;
    EXPECT_FALSE(c.summary.empty()) << c.name;
  }
  EXPECT_EQ(fault_mask_of(kAllFaults), kAllNodeFaults);
  EXPECT_EQ(fault_mask_of(static_cast<std::uint16_t>(FaultCode::internal)),
            bit_of(NodeFault::emergency_stop) | bit_of(NodeFault::stop_timeout));
  EXPECT_EQ(fault_mask_of(static_cast<std::uint16_t>(FaultCode::over_temperature)), 0U);
  EXPECT_EQ(fault_code_of(1U << 20), FaultCode::internal);  // a bit without a cause
  EXPECT_EQ(find_fault_cause(1U << 20), nullptr);
  // An axis not yet homed says so, whatever else is latched.
  EXPECT_EQ(axis_fault_bits_of(0, /*homed=*/false), axis_fault::kNotHomed);
  EXPECT_EQ(axis_fault_bits_of(bit_of(NodeFault::heartbeat_lost), /*homed=*/true),
            axis_fault::kWatchdog);
}

TEST(FaultCatalogue, ActiveFaultsAreNamedByTheirCodes) {
  const auto bit = [](FaultCode c) { return 1U << static_cast<unsigned>(c); };
  EXPECT_EQ(active_fault_names(0).view(), "");
  EXPECT_EQ(
      active_fault_names(bit(FaultCode::watchdog_expired) | bit(FaultCode::following_error)).view(),
      "watchdog_expired, following_error");
  EXPECT_EQ(active_fault_names(1U << 30).view(), "30");  // beyond the codes: by number
}

TEST(WireUnits, RoundingIsLroundsExactlyAcrossTheRange) {
  // The firmware cannot use <cmath>; its rounding must be the host's std::lround, value for
  // value, or a parameter or target would land one µrad apart on the two sides.
  std::mt19937_64 rng{20261224};
  std::uniform_real_distribution<double> any(-2.2e9, 2.2e9);
  std::uniform_int_distribution<std::int64_t> whole(-2'000'000'000, 2'000'000'000);
  for (int i = 0; i < 200'000; ++i) {
    const double x = any(rng);
    ASSERT_EQ(units::round_half_away(x), std::lround(x)) << x;
    const double half = static_cast<double>(whole(rng)) + 0.5;  // exact ties
    ASSERT_EQ(units::round_half_away(half), std::lround(half)) << half;
    ASSERT_EQ(units::round_half_away(-half), std::lround(-half)) << -half;
  }
  for (const double x : {0.0, -0.0, 0.5, -0.5, 0.49999999999999994, -0.49999999999999994, 1.5, 2.5,
                         4503599627370495.5, -4503599627370495.5, 9007199254740993.0})
    EXPECT_EQ(units::round_half_away(x), std::lround(x)) << x;
}

TEST(WireUnits, TelemetrySaturatesAndCommandsRefuseWhatDoesNotFit) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(units::to_urad(0.5236), 523600);
  EXPECT_EQ(units::to_urad(1e9), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(units::to_urad(-kInf), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(units::to_urad(kNan), 0);
  EXPECT_EQ(units::micro_to_compact(40'000'000), std::numeric_limits<std::int16_t>::max());
  EXPECT_EQ(units::micro_to_compact(-1'500), -2);  // −1.5 mrad/s, half away from zero
  EXPECT_EQ(units::to_micro_checked(-2100.0), -2'100'000'000);
  for (const double bad : {2100.0000006, -2100.0000006, 1e300, kInf, -kInf, kNan})
    EXPECT_FALSE(units::to_micro_checked(bad)) << bad;
  EXPECT_DOUBLE_EQ(units::from_micro(-1'500'000), -1.5);
  EXPECT_DOUBLE_EQ(units::from_milli(-1'500), -1.5);
}

}  // namespace
