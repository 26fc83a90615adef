// The numbers of a run (report.hpp: Metrics): errors against the truth, the NEES and its χ²
// bounds.
#include "vergence/report/report.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "detail.hpp"
#include "vergence/common/angles.hpp"

namespace vergence::report {
namespace detail {

double position_error(const common::GroundPose& truth, const common::GroundPose& estimate) {
  return std::hypot(truth.x_m - estimate.x_m, truth.z_m - estimate.z_m);
}

double heading_error(const common::GroundPose& truth, const common::GroundPose& estimate) {
  return wrap_heading(truth.phi_rad - estimate.phi_rad);
}

// e^T P^-1 e over (x, z, phi), or nothing when P is not positive definite or e not finite.
std::optional<double> step_nees(const StepRecord& s) {
  const Eigen::Matrix3d& p = s.pose_covariance;
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Matrix3d sym = 0.5 * (p + p.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() >= kMinEigenvalue)) {
    return std::nullopt;
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(sym);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d e(s.truth.x_m - s.estimate.x_m, s.truth.z_m - s.estimate.z_m,
                          heading_error(s.truth, s.estimate));
  if (!e.allFinite()) return std::nullopt;
  const double nees = e.dot(llt.solve(e));
  if (!std::isfinite(nees)) return std::nullopt;
  return nees;
}

// Inverse of the standard normal CDF by bisection on erfc (exact to double precision).
double normal_quantile(double p) {
  double lo = -40.0;
  double hi = 40.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// 2 * sqrt of the largest eigenvalue of a 2x2 symmetric matrix [[a, b], [b, c]].
double two_sigma_major(double a, double b, double c) {
  const double mean = 0.5 * (a + c);
  const double diff = 0.5 * (a - c);
  const double lmax = mean + std::sqrt(diff * diff + b * b);
  return 2.0 * std::sqrt(std::max(lmax, 0.0));
}

}  // namespace detail

using namespace detail;

double wrap_heading(double rad) {
  return common::wrap_angle(rad);
}

double chi2_quantile_wilson_hilferty(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) return kNaN;
  const double h = 2.0 / (9.0 * dof);
  const double base = std::max(0.0, 1.0 - h + normal_quantile(p) * std::sqrt(h));
  return dof * base * base * base;
}

Metrics compute_metrics(const RunRecord& run) {
  Metrics m;
  m.final_position_error_m = kNaN;
  m.final_heading_error_rad = kNaN;
  m.max_position_error_m = kNaN;
  m.mean_robot_nees = kNaN;
  m.robot_nees_bound_95 = kNaN;
  m.robot_nees_inside_95 = kNaN;
  if (!run.steps.empty()) {
    const auto& last = run.steps.back();
    m.final_position_error_m = position_error(last.truth, last.estimate);
    m.final_heading_error_rad = std::abs(heading_error(last.truth, last.estimate));
    double max_err = 0.0;
    double nees_sum = 0.0;
    std::uint64_t inside = 0;
    const double step_bound = chi2_quantile_wilson_hilferty(0.95, 3.0);
    for (const auto& s : run.steps) {
      const double e = position_error(s.truth, s.estimate);
      // A non-finite error anywhere makes the maximum undefined (null), never silently small.
      max_err = std::isfinite(e) && std::isfinite(max_err) ? std::max(max_err, e) : kNaN;
      if (const auto nees = step_nees(s)) {
        nees_sum += *nees;
        ++m.nees_steps;
        if (*nees <= step_bound) ++inside;
      }
    }
    m.max_position_error_m = max_err;
    if (m.nees_steps > 0) {
      const auto k = static_cast<double>(m.nees_steps);
      m.mean_robot_nees = nees_sum / k;
      m.robot_nees_bound_95 = chi2_quantile_wilson_hilferty(0.975, 3.0 * k) / k;
      m.robot_nees_inside_95 = static_cast<double>(inside) / k;
    }
  }
  m.features_initialised = run.features_initialised;
  m.features_deleted = run.features_deleted;
  m.measurements = run.measurements;
  m.fixation_switches = run.fixation_switches;
  m.sim_time_s = run.sim_time_s;
  m.wall_time_s = run.wall_time_s;
  m.real_time_factor = run.wall_time_s != 0.0 && std::isfinite(run.wall_time_s)
                           ? run.sim_time_s / run.wall_time_s
                           : 0.0;
  m.extra = run.extra_metrics;
  return m;
}

}  // namespace vergence::report
