// What the files of a run's outputs share (private to host/report): the file writer that names
// the file in every error, the per-step numbers the metrics and the figures both use, the keys
// metrics.json reserves, and the small SVG kit the report's figures are drawn with.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/common/pose.hpp"
#include "vergence/report/record.hpp"

namespace vergence::report::detail {

namespace fs = std::filesystem;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kMinEigenvalue = 1e-12;
inline constexpr std::size_t kMaxPolylinePoints = 2000;

// Files

// Opens file, lets body write into it and checks the stream afterwards; every failure names the
// file.
template <class Body>
void write_file(const fs::path& file, Body&& body) {
  std::ofstream out(file, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!out.is_open()) {
    throw std::runtime_error("cannot open " + file.string() + " for writing");
  }
  body(out);
  out.flush();
  if (!out.good()) throw std::runtime_error("error writing " + file.string());
  out.close();
  if (out.fail()) throw std::runtime_error("error closing " + file.string());
}

// --- numbers (metrics.cpp) -------------------------------------------------------------------
double position_error(const common::GroundPose& truth, const common::GroundPose& estimate);
double heading_error(const common::GroundPose& truth, const common::GroundPose& estimate);
std::optional<double> step_nees(const StepRecord& s);
double normal_quantile(double p);
double two_sigma_major(double a, double b, double c);

// The keys of metrics.json's own numbers; an extra metric by one of these names is written only
// in "extra".
inline constexpr std::string_view kStandardKeys[] = {"scenario",
                                                     "seed",
                                                     "final_position_error_m",
                                                     "final_heading_error_rad",
                                                     "max_position_error_m",
                                                     "mean_robot_nees",
                                                     "robot_nees_bound_95",
                                                     "robot_nees_inside_95",
                                                     "nees_steps",
                                                     "features_initialised",
                                                     "features_deleted",
                                                     "measurements",
                                                     "failed_measurements",
                                                     "fixation_switches",
                                                     "sim_time_s",
                                                     "wall_time_s",
                                                     "real_time_factor",
                                                     "interrupted",
                                                     "interrupted_by",
                                                     "head_link_lost",
                                                     "head_link_lost_at_s",
                                                     "head_faulted",
                                                     "head_faulted_at_s",
                                                     "extra"};

// --- the SVG kit (svg.cpp) -------------------------------------------------------------------

// A rectangle of the page and the data range drawn in it.
struct Frame {
  double left = 0.0, top = 0.0, width = 1.0, height = 1.0;
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  bool log_y = false;

  [[nodiscard]] double X(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  [[nodiscard]] double Y(double y) const {
    if (log_y) {
      const double ly = std::log10(std::max(y, 1e-300));
      return top + height - (ly - std::log10(y0)) / (std::log10(y1) - std::log10(y0)) * height;
    }
    return top + height - (y - y0) / (y1 - y0) * height;
  }
  [[nodiscard]] double bottom() const { return top + height; }
  [[nodiscard]] double right() const { return left + width; }
};

// One path through the points, broken where a point is missing (nullopt), at most
// kMaxPolylinePoints points.
struct Series {
  std::vector<double> t;
  std::vector<std::optional<double>> v;
};

std::string escape(std::string_view s);
std::string px(double v);
std::string human(double v, int digits = 4);
std::vector<std::size_t> decimate(std::size_t n, std::size_t max_points = kMaxPolylinePoints);
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
double nice_length(double target);
const char* feature_colour(std::uint32_t id);
const char* kind_colour(const std::string& kind);
std::string svg_open(double w, double h, std::string_view label);
void svg_message(std::string& s, const Frame& f, std::string_view text);
void svg_time_axis(std::string& s, const Frame& f, std::string_view x_title,
                   bool time_labels = true);
void svg_axes(std::string& s, const Frame& f, std::string_view x_title, std::string_view y_title,
              bool time_labels = true);
std::string path_data(const Series& series, const Frame& f);
void svg_series(std::string& s, const Series& series, const Frame& f, std::string_view colour,
                std::string_view dash, std::string_view css_class);

}  // namespace vergence::report::detail
