// vergence calibrate stereo --left GLOB --right GLOB --board COLSxROWS --square METRES
//                           --out FILE [--model joint|opencv-sample]
// Pairs the sorted left and right images, finds the chessboard (COLSxROWS inner corners) in
// both, runs OpenCV's stereo calibration and writes the stereo model (host/vision camera.hpp
// documents the keys). Prints the reprojection RMS and the mean epipolar error.
#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/vision/calibration.hpp"
#include "vergence/vision/error.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace {

using vergence::app::CommandError;
namespace vision = vergence::vision;

struct CalibrateArgs {
  std::string left;
  std::string right;
  std::string board;
  double square_m = 0.0;
  std::string out;
  std::string model = "joint";
};

void run_stereo(const CalibrateArgs& a) {
  try {
    const vision::ChessboardSpec board = vision::parse_board(a.board, a.square_m);
    const auto left = vision::expand_glob(a.left);
    const auto right = vision::expand_glob(a.right);
    vision::CalibrationModel model = vision::CalibrationModel::per_camera_then_joint;
    if (a.model == "opencv-sample") {
      model = vision::CalibrationModel::opencv_sample;
    } else if (a.model != "joint") {
      throw vergence::app::usage_error("--model " + a.model + ": expected joint or opencv-sample");
    }
    const auto r = vision::calibrate_stereo(left, right, board, 3, model);
    vision::save_stereo_model(a.out, r.model);
    for (const auto& s : r.skipped)
      std::printf("skipped %s\n", s.c_str());
    std::printf("pairs used: %zu of %zu\n", r.used_left.size(), left.size());
    std::printf("RMS reprojection error: %.4f px\n", r.model.rms_px);
    std::printf("mean epipolar error: %.4f px\n", r.mean_epipolar_error_px);
    std::printf("baseline: %.4f m\n", std::sqrt(r.model.T.dot(r.model.T)));
    std::printf("wrote %s\n", a.out.c_str());
  } catch (const vision::VisionError& e) {
    throw CommandError{e.what()};
  }
}

const vergence::app::CommandRegistration reg{
    "calibrate", [](CLI::App& top) {
      auto* cal = top.add_subcommand("calibrate", "Calibrate cameras");
      cal->require_subcommand(1);
      auto args = std::make_shared<CalibrateArgs>();
      auto* st = cal->add_subcommand("stereo", "Chessboard stereo calibration (OpenCV)");
      st->add_option("--left", args->left, "glob of the left images, e.g. 'left*.jpg'")->required();
      st->add_option("--right", args->right, "glob of the right images")->required();
      st->add_option("--board", args->board, "inner corners COLSxROWS, e.g. 9x6")->required();
      st->add_option("--square", args->square_m, "square size in metres")
          ->required()
          ->check(vergence::app::positive_number());
      st->add_option("--out", args->out, "output FileStorage YAML")->required();
      st->add_option("--model", args->model,
                     "joint (each camera, then jointly; default) or opencv-sample (the constraints "
                     "of OpenCV's stereo_calib sample)");
      st->callback([args] { run_stereo(*args); });
    }};

}  // namespace
