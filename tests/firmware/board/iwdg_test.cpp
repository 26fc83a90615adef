#include "vergence/board/iwdg.hpp"

#include <gtest/gtest.h>

namespace {

using namespace vergence::board;

TEST(Iwdg, TimingPicksTheSmallestPrescalerThatReaches) {
  // 1.5 s: /4 and /8 would need 12000 and 6000 counts (over 12 bits), /16 needs 3000.
  const IwdgTiming t = iwdg_timing(1'500);
  EXPECT_EQ(t.prescaler_code, 2u);
  EXPECT_EQ(t.reload, 3000u);
  EXPECT_EQ(iwdg_timeout_ms(t, kLsiNominalHz), 1'500u);
  // The LSI's spread: 1.02 s on a fast part, 2.82 s on a slow one.
  EXPECT_EQ(iwdg_timeout_ms(t, kLsiMaxHz), 1'021u);
  EXPECT_EQ(iwdg_timeout_ms(t, kLsiMinHz), 2'823u);
}

TEST(Iwdg, TimingCoversTheRange) {
  EXPECT_EQ(iwdg_timing(1).prescaler_code, 0u);  // 8 counts at /4
  EXPECT_EQ(iwdg_timing(1).reload, 8u);
  const IwdgTiming longest = iwdg_timing(32'760);
  EXPECT_EQ(longest.prescaler_code, 6u);
  EXPECT_EQ(longest.reload, 4095u);
  EXPECT_EQ(iwdg_timing(40'000).reload, 0u);  // out of reach
  for (std::uint32_t ms = 1; ms <= 32'000; ms += 97) {
    const IwdgTiming t = iwdg_timing(ms);
    ASSERT_GE(t.reload, 1u) << ms;
    ASSERT_LE(t.reload, 4095u) << ms;
    // Within one counter period of the request.
    const std::uint32_t period_ms = (4u << t.prescaler_code) * 1000u / kLsiNominalHz + 1;
    const std::uint32_t got = iwdg_timeout_ms(t, kLsiNominalHz);
    ASSERT_LE(got > ms ? got - ms : ms - got, period_ms) << ms;
  }
}

}  // namespace
