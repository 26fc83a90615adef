// `vergence head flash` end to end: the CLI against `vergence-hil --pty` (the firmware core
// with the board's bootloader logic over its emulated application slot). The images are a
// synthetic one of another version and the real head-controller.bin of the firmware build.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "headlink/image.hpp"
#include "hil_process.hpp"
#include "shell.hpp"
#include "test_image.hpp"

namespace {

namespace fs = std::filesystem;
namespace image = headlink::image;

using vergence::test::fresh_dir;
using vergence::test::Output;
using vergence::test::run;

fs::path write_image(const fs::path& path, image::Version v, std::size_t payload = 30000) {
  const auto img = vergence::boot::test::make_image(v, payload);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
  return path;
}

class HeadFlash : public ::testing::Test {
 protected:
  HeadFlash()
      : dir_(fresh_dir("head_flash")),
        hil_(VERGENCE_HIL_EXE, VERGENCE_SOURCE_DIR "/config/robot/default.yaml", 120.0,
             {"--app-slot", (dir_ / "slot.bin").string()}) {}
  ~HeadFlash() override { fs::remove_all(dir_); }

  std::string head(const std::string& args) const {
    return std::string(VERGENCE_EXE) + " head " + args + " --serial " + hil_.pty();
  }

  fs::path dir_;
  vergence::test::HilProcess hil_;
};

TEST_F(HeadFlash, UpdatesTheControllerAndItReportsTheNewVersion) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto img = write_image(dir_ / "v2.bin", {2, 3, 4});
  const Output flash = run(head("flash " + img.string()));
  ASSERT_EQ(flash.status, 0) << flash.text;
  EXPECT_NE(flash.text.find("image: head-controller 2.3.4"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("flash: writing"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("100%"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("flashed 2.3.4 (was " VERGENCE_VERSION_TEXT ")"), std::string::npos)
      << flash.text;
  EXPECT_NE(flash.text.find("parameters: "), std::string::npos) << flash.text;
  const Output status = run(head("status"));
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("firmware 2.3.4"), std::string::npos) << status.text;
}

TEST_F(HeadFlash, TheFirmwareBuildsOwnImageFlashesToo) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path real = fs::path(VERGENCE_FIRMWARE_DIR) / "head-controller.bin";
  ASSERT_TRUE(fs::exists(real)) << real
                                << " is missing: build the firmware preset first "
                                   "(scripts/test does)";
  const Output flash = run(head("flash --quiet " + real.string()));
  ASSERT_EQ(flash.status, 0) << flash.text;
  EXPECT_NE(flash.text.find("flashed " VERGENCE_VERSION_TEXT), std::string::npos) << flash.text;
}

TEST_F(HeadFlash, ABadImageIsRefusedBeforeAnythingIsSent) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto img = write_image(dir_ / "bad.bin", {9, 0, 0});
  {
    std::fstream f(img, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(image::kHeaderAreaBytes) + 1000);
    f.put('\x55');
  }
  const Output flash = run(head("flash " + img.string()));
  EXPECT_NE(flash.status, 0);
  EXPECT_NE(flash.text.find("not a head-controller image"), std::string::npos) << flash.text;
  const Output missing = run(head("flash " + (dir_ / "nothing.bin").string()));
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.text.find("no such image file"), std::string::npos) << missing.text;
  const Output status = run(head("status"));
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("firmware " VERGENCE_VERSION_TEXT), std::string::npos) << status.text;
}

}  // namespace
