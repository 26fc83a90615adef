// The writer of a `vergence run`'s outputs (docs/run-outputs.md): metrics.json,
// trajectory_est.tum, trajectory_gt.tum, map.yaml and report.html, all from one RunRecord.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vergence/report/record.hpp"

namespace vergence::report {

// The numbers of a run. Every field goes into metrics.json under its own name. A value that is
// undefined for the record (an error of a run without steps, the NEES of a run without a usable
// covariance) is NaN here and null in metrics.json.
struct Metrics {
  double final_position_error_m = 0.0;   // |truth - estimate| on (x, z) at the last step
  double final_heading_error_rad = 0.0;  // |wrap(phi_truth - phi_est)| at the last step
  double max_position_error_m = 0.0;     // largest |truth - estimate| on (x, z) over the steps
  double mean_robot_nees = 0.0;          // mean of e^T P^-1 e over (x, z, phi), steps used
  // Upper end of the two-sided 95 % interval of the mean NEES over nees_steps steps:
  // chi2inv(0.975, 3 n) / n, by the Wilson-Hilferty approximation.
  double robot_nees_bound_95 = 0.0;
  std::uint64_t nees_steps = 0;  // steps whose pose covariance was positive definite and used
  // Fraction of those steps whose NEES lies inside the single step's 95 % bound,
  // chi2inv(0.95, 3) = 7.81: about 0.95 or more for a consistent (or cautious) filter.
  double robot_nees_inside_95 = 0.0;
  std::uint64_t features_initialised = 0;
  std::uint64_t features_deleted = 0;
  std::uint64_t measurements = 0;
  std::uint64_t fixation_switches = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;  // sim_time_s / wall_time_s, 0 if wall_time_s is 0
  std::vector<std::pair<std::string, double>> extra;  // RunRecord::extra_metrics
};

// Heading errors are wrapped to (-pi, pi]. NEES per step is e^T P^-1 e over (x, z, phi) with
// e = truth - estimate (phi wrapped); a step whose covariance is not positive definite (Cholesky
// fails, smallest eigenvalue < 1e-12, or a non-finite entry) is skipped.
Metrics compute_metrics(const RunRecord& run);

// Wraps an angle to (-pi, pi].
double wrap_heading(double rad);

// chi2inv(p, dof) by the Wilson-Hilferty approximation (relative error < 0.3 % at dof 3 and
// p = 0.975, < 1e-5 at dof 300). p in (0, 1), dof > 0.
double chi2_quantile_wilson_hilferty(double p, double dof);

// metrics.json: the Metrics fields, "scenario", "seed", "failed_measurements", the extra metrics
// both as top-level keys (unless the name is a standard key) and in an "extra" object. Non-finite
// numbers are written as null.
void write_metrics_json(const Metrics& m, const RunRecord& run, const std::filesystem::path& file);

// TUM trajectory "t x y z qx qy qz qw", the truth or the estimate of every step: position
// (x_m, 0, z_m), rotation about +y by phi: q = (0, sin(phi/2), 0, cos(phi/2)) with phi wrapped
// to (-pi, pi]; 9 significant digits. One '#' header line; steps with a non-finite pose are left
// out.
void write_tum(const RunRecord& run, bool truth, const std::filesystem::path& file);

// map.yaml: the final map; per feature id, label, kind, position [x, y, z], covariance (3 rows
// of 3), attempts, successes and truth [x, y, z] when known. Full double precision.
void write_map_yaml(const RunRecord& run, const std::filesystem::path& file);

// report.html: one self-contained page with inline SVG figures (top views, V_S traces, the
// fixation timeline, errors with their 2-sigma bounds) and the table of metrics.
void write_report_html(const Metrics& m, const RunRecord& run, const std::filesystem::path& file);

// Creates dir and writes metrics.json, trajectory_est.tum, trajectory_gt.tum, map.yaml and
// report.html into it. Every writer throws std::runtime_error naming the file on I/O failure.
void write_run_outputs(const RunRecord& run, const std::filesystem::path& dir);

}  // namespace vergence::report
