#include "vergence/board/flash_layout.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace {

namespace layout = vergence::board::layout;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// "NAME = 0x08010000;" or "NAME = 192K;" from ld/layout.ld. A hand-written scan rather than
// std::regex: GCC 12 reports false -Wmaybe-uninitialized inside <regex> in the asan build.
std::map<std::string, std::uint64_t> ld_symbols(const std::string& text) {
  std::map<std::string, std::uint64_t> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line, ';');) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string name = line.substr(0, eq);
    std::string value = line.substr(eq + 1);
    const auto trim = [](std::string& t) {
      const auto b = t.find_first_not_of(" \t\r\n");
      const auto e = t.find_last_not_of(" \t\r\n");
      t = b == std::string::npos ? std::string{} : t.substr(b, e - b + 1);
    };
    trim(name);
    trim(value);
    // The name is the last word before '=' (comments and other text may precede it).
    const auto space = name.find_last_of(" \t\n*/");
    if (space != std::string::npos) name = name.substr(space + 1);
    if (name.empty() || name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ_") != std::string::npos)
      continue;
    const bool kib = !value.empty() && value.back() == 'K';
    if (kib) value.pop_back();
    std::size_t used = 0;
    std::uint64_t v = 0;
    try {
      v = std::stoull(value, &used, 0);
    } catch (const std::exception&) {
      continue;
    }
    if (used != value.size()) continue;
    out[name] = kib ? v * 1024 : v;
  }
  return out;
}

const std::string kLdDir = std::string(VERGENCE_SOURCE_DIR) + "/firmware/board/stm32f405/ld/";

TEST(FlashLayout, LinkerLayoutAgreesWithTheHeader) {
  const auto text = read(kLdDir + "layout.ld");
  ASSERT_FALSE(text.empty()) << kLdDir << "layout.ld";
  const auto s = ld_symbols(text);
  EXPECT_EQ(s.at("BOOT_BASE"), layout::kBootBase);
  EXPECT_EQ(s.at("BOOT_BYTES"), layout::kBootBytes);
  EXPECT_EQ(s.at("PARAMS_A_BASE"), layout::kParamsABase);
  EXPECT_EQ(s.at("PARAMS_B_BASE"), layout::kParamsBBase);
  EXPECT_EQ(s.at("PARAMS_BYTES"), layout::kParamsBytes);
  EXPECT_EQ(s.at("APP_SLOT_BASE"), layout::kAppSlotBase);
  EXPECT_EQ(s.at("APP_SLOT_BYTES"), layout::kAppSlotBytes);
  EXPECT_EQ(s.at("APP_HEADER_BYTES"), headlink::image::kHeaderAreaBytes);
  EXPECT_EQ(s.at("SRAM_BASE"), layout::kSramBase);
  EXPECT_EQ(s.at("SRAM_BYTES"), layout::kSramBytes);
  EXPECT_EQ(s.at("BOOT_REQUEST_BYTES"), layout::kBootRequestBytes);
  EXPECT_EQ(s.at("APP_FLASH_BUDGET"), layout::kAppFlashBudgetBytes);
  EXPECT_EQ(s.at("APP_RAM_BUDGET"), layout::kAppRamBudgetBytes);
}

TEST(FlashLayout, AppLinkerScriptPlacesHeaderAndVectorsInTheSlot) {
  const auto text = read(kLdDir + "app.ld");
  EXPECT_NE(text.find("HEADER (r)  : ORIGIN = 0x08010000, LENGTH = 512"), std::string::npos);
  EXPECT_NE(text.find("CODE (rx)   : ORIGIN = 0x08010200"), std::string::npos);
  EXPECT_NE(text.find("NOINIT (rw) : ORIGIN = 0x20000000, LENGTH = 16"), std::string::npos);
}

TEST(FlashLayout, SectorsTileTheFlash) {
  std::uint32_t next = layout::kFlashBase;
  for (const auto& s : layout::kSectors) {
    EXPECT_EQ(s.base, next) << "sector " << int{s.number};
    next = s.base + s.bytes;
  }
  EXPECT_EQ(next, layout::kFlashBase + layout::kFlashBytes);
  EXPECT_FALSE(layout::sector_of(0x0810'0000u).has_value());
  EXPECT_EQ(layout::sector_of(0x0800'C123u)->number, 3);
}

TEST(FlashLayout, WithinRejectsOverflowingRanges) {
  EXPECT_TRUE(layout::within(0x0801'0000u, 16, 0x0801'0000u, 16));
  EXPECT_FALSE(layout::within(0x0801'0001u, 16, 0x0801'0000u, 16));
  EXPECT_FALSE(layout::within(0xFFFF'FFF0u, 0x20, 0x0800'0000u, 0xF800'0000u));
  EXPECT_FALSE(layout::within(0x07FF'FFFFu, 1, 0x0800'0000u, 16));
}

}  // namespace
