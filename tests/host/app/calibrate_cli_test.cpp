// `vergence calibrate stereo` as a user runs it (issue #8), on OpenCV's real sample pairs
// (left01.jpg … right14.jpg from Debian's opencv-doc, which scripts/setup installs): it prints
// the RMS that OpenCV's own stereo sample gets on them and writes a stereo model that loads;
// bad input gives a clear error and a nonzero exit.
#include "vergence/vision/camera.hpp"

#include "cli_support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#ifdef VERGENCE_EXE
namespace vergence::app {
namespace {

namespace fs = std::filesystem;

const fs::path kSamples{"/usr/share/doc/opencv-doc/examples/data/"};
// OpenCV 4.6.0's samples/cpp/stereo_calib.cpp on these 13 pairs prints "done with RMS
// error=0.634183" (tests/host/vision/calibration_test.cpp has the provenance).
constexpr double kReferenceRmsPx = 0.634183;

using testing::CliResult;

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kSamples / "left01.jpg")) << "install opencv-doc (scripts/setup)";
    dir_ = fs::temp_directory_path() /
           ("vergence-calibrate-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "pairs");
    // The 13 pairs of OpenCV's sample list (there is no 10), and nothing else, in one folder.
    for (const int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
      for (const char* side : {"left", "right"}) {
        char name[32];
        std::snprintf(name, sizeof name, "%s%02d.jpg", side, i);
        fs::create_symlink(kSamples / name, dir_ / "pairs" / name);
      }
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult calibrate(const std::string& args) const {
    return testing::run_cli(VERGENCE_EXE, "calibrate stereo " + args, dir_);
  }

  std::string pairs(const char* side) const {
    return "'" + (dir_ / "pairs").string() + "/" + side + "*.jpg'";
  }
  fs::path dir_;
};

TEST_F(CalibrateCli, CalibratesOpenCVsSamplePairsAsOpenCVsSampleDoes) {
  const fs::path out = dir_ / "stereo.yaml";
  const CliResult r =
      calibrate("--left " + pairs("left") + " --right " + pairs("right") +
                " --board 9x6 --square 0.025 --model opencv-sample --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pairs used: 13 of 13"), std::string::npos) << r.out;
  // "RMS reprojection error: 0.634 px" (std::regex is avoided: GCC 12 warns inside it under
  // the sanitizers, and warnings are errors).
  const std::string label = "RMS reprojection error: ";
  const auto at = r.out.find(label);
  ASSERT_NE(at, std::string::npos) << r.out;
  const double rms = std::stod(r.out.substr(at + label.size()));
  EXPECT_NE(r.out.find(" px", at), std::string::npos) << r.out;
  EXPECT_NEAR(rms, kReferenceRmsPx, 0.02);
  EXPECT_NE(r.out.find("wrote " + out.string()), std::string::npos);
  const vision::StereoModel model = vision::load_stereo_model(out.string());
  EXPECT_EQ(model.left.width_px, 640);
  EXPECT_EQ(model.right.height_px, 480);
  EXPECT_NEAR(model.rms_px, rms, 1e-3);
}

TEST_F(CalibrateCli, BadInputIsAClearErrorAndANonzeroExit) {
  const std::string out = " --out " + (dir_ / "stereo.yaml").string();
  // No image matches the glob.
  CliResult r = calibrate("--left '" + (dir_ / "none").string() + "/*.jpg' --right " +
                          pairs("right") + " --board 9x6 --square 0.025" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find((dir_ / "none").string()), std::string::npos) << r.err;
  // A board that is not COLSxROWS.
  r = calibrate("--left " + pairs("left") + " --right " + pairs("right") +
                " --board 9by6 --square 0.025" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("9by6"), std::string::npos) << r.err;
  // A board that is not the one in the images: no pair is usable.
  r = calibrate("--left " + pairs("left") + " --right " + pairs("right") +
                " --board 5x4 --square 0.025" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("check --board"), std::string::npos) << r.err;
  // An unknown model.
  r = calibrate("--left " + pairs("left") + " --right " + pairs("right") +
                " --board 9x6 --square 0.025 --model fancy" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--model fancy"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "stereo.yaml"));
}

}  // namespace
}  // namespace vergence::app
#endif
