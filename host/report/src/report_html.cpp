// report.html: one self-contained page with inline SVG figures (top views, V_S traces, the
// fixation timeline, errors with their 2σ bounds) and the table of metrics.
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
namespace {

using namespace detail;

std::pair<double, double> time_range(const RunRecord& run) {
  double t0 = std::numeric_limits<double>::infinity();
  double t1 = -std::numeric_limits<double>::infinity();
  for (const auto& s : run.steps) {
    if (!std::isfinite(s.t_s)) continue;
    t0 = std::min(t0, s.t_s);
    t1 = std::max(t1, s.t_s);
  }
  if (!(t0 <= t1)) return {0.0, 1.0};
  if (t1 - t0 < 1e-9) return {t0 - 0.5, t1 + 0.5};
  return {t0, t1};
}

// Labels of the features: the world file's label or "#id".
std::map<std::uint32_t, std::string> feature_names(const RunRecord& run) {
  std::map<std::uint32_t, std::string> names;
  auto add = [&](const FeatureSnapshot& f) {
    auto& n = names[f.id];
    if (n.empty() && !f.label.empty()) n = f.label;
  };
  for (const auto& snap : run.snapshots) {
    for (const auto& f : snap.features)
      add(f);
  }
  for (const auto& f : run.final_map)
    add(f);
  for (auto& [id, n] : names) {
    if (n.empty()) n = fmt::format("#{}", id);
  }
  return names;
}

std::string name_of(const std::map<std::uint32_t, std::string>& names, std::uint32_t id) {
  const auto it = names.find(id);
  return it != names.end() ? it->second : fmt::format("#{}", id);
}

// ---------------------------------------------------------------------------------------------
// Figure 1: top views

struct PlanView {
  double xmin = -1.0, xmax = 1.0, zmin = -1.0, zmax = 1.0;  // world extent
  double scale = 100.0;                                     // pixels per metre
  double margin = 14.0;
  [[nodiscard]] double width_px() const { return (xmax - xmin) * scale + 2 * margin; }
  [[nodiscard]] double height_px() const { return (zmax - zmin) * scale + 2 * margin + 26; }
  // +x to the LEFT of the page, +z up the page.
  [[nodiscard]] double X(double x) const { return margin + (xmax - x) * scale; }
  [[nodiscard]] double Y(double z) const { return margin + (zmax - z) * scale; }
};

PlanView plan_view(const RunRecord& run) {
  double xmin = std::numeric_limits<double>::infinity();
  double xmax = -xmin;
  double zmin = xmin;
  double zmax = -xmin;
  auto add = [&](double x, double z) {
    if (!std::isfinite(x) || !std::isfinite(z)) return;
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  };
  for (const auto& seg : run.scene_outline) {
    add(seg.x0_m, seg.z0_m);
    add(seg.x1_m, seg.z1_m);
  }
  for (const auto& [x, z] : run.waypoints)
    add(x, z);
  for (const auto& s : run.steps) {
    add(s.truth.x_m, s.truth.z_m);
    add(s.estimate.x_m, s.estimate.z_m);
  }
  auto add_features = [&](const std::vector<FeatureSnapshot>& features) {
    for (const auto& f : features) {
      add(f.position.x(), f.position.z());
      if (f.truth) add(f.truth->x(), f.truth->z());
    }
  };
  for (const auto& snap : run.snapshots) {
    add(snap.truth.x_m, snap.truth.z_m);
    add(snap.estimate.x_m, snap.estimate.z_m);
    add_features(snap.features);
  }
  add_features(run.final_map);
  if (!(xmin <= xmax)) {
    xmin = zmin = -1.0;
    xmax = zmax = 1.0;
  }
  // At least 2 m across, at most 1:2.5 aspect, 8 % margin.
  auto widen = [](double& lo, double& hi, double min_span) {
    const double span = hi - lo;
    if (span < min_span) {
      const double c = 0.5 * (lo + hi);
      lo = c - min_span / 2;
      hi = c + min_span / 2;
    }
  };
  widen(xmin, xmax, 2.0);
  widen(zmin, zmax, 2.0);
  widen(xmin, xmax, (zmax - zmin) / 2.5);
  widen(zmin, zmax, (xmax - xmin) / 2.5);
  const double px_ = 0.08 * (xmax - xmin);
  const double pz = 0.08 * (zmax - zmin);
  PlanView v;
  v.xmin = xmin - px_;
  v.xmax = xmax + px_;
  v.zmin = zmin - pz;
  v.zmax = zmax + pz;
  v.scale = std::min(560.0 / (v.xmax - v.xmin), 560.0 / (v.zmax - v.zmin));
  return v;
}

// A 2-sigma ellipse of the (x, z) block [[a, b], [b, c]] as polygon points on the page.
std::string ellipse_points(const PlanView& v, double cx, double cz, double a, double b, double c) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) return {};
  Eigen::Matrix2d m;
  m << a, b, b, c;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
  if (eig.info() != Eigen::Success) return {};
  const Eigen::Vector2d l = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * 2.0;
  if (l.maxCoeff() * v.scale < 0.5) return {};  // smaller than a pixel: nothing to draw
  const Eigen::Matrix2d r = eig.eigenvectors();
  std::string pts;
  constexpr int kN = 48;
  for (int k = 0; k < kN; ++k) {
    const double th = 2 * kPi * k / kN;
    const Eigen::Vector2d d = r * Eigen::Vector2d(l(0) * std::cos(th), l(1) * std::sin(th));
    fmt::format_to(std::back_inserter(pts), "{},{} ", px(v.X(cx + d(0))), px(v.Y(cz + d(1))));
  }
  return pts;
}

// An oriented triangle for a robot pose: tip forward (sin phi, cos phi).
std::string robot_triangle(const PlanView& v, const common::GroundPose& p, std::string_view fill,
                           std::string_view stroke) {
  if (!std::isfinite(p.x_m) || !std::isfinite(p.z_m) || !std::isfinite(p.phi_rad)) return {};
  const double cx = v.X(p.x_m);
  const double cy = v.Y(p.z_m);
  // Page directions: forward in W (sin, cos) -> page (-sin, -cos); left in W (cos, -sin) ->
  // page (-cos, sin).
  const double fx = -std::sin(p.phi_rad);
  const double fy = -std::cos(p.phi_rad);
  const double lx = -std::cos(p.phi_rad);
  const double ly = std::sin(p.phi_rad);
  constexpr double kLen = 13.0;
  constexpr double kHalf = 6.0;
  return fmt::format(
      "<polygon points=\"{},{} {},{} {},{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"1.2\"/>\n",
      px(cx + fx * kLen * 0.65), px(cy + fy * kLen * 0.65), px(cx - fx * kLen * 0.35 + lx * kHalf),
      px(cy - fy * kLen * 0.35 + ly * kHalf), px(cx - fx * kLen * 0.35 - lx * kHalf),
      px(cy - fy * kLen * 0.35 - ly * kHalf), fill, stroke);
}

std::string trajectory_points(const PlanView& v, const RunRecord& run, double t_end, bool truth) {
  std::vector<std::size_t> steps;
  for (std::size_t i = 0; i < run.steps.size(); ++i) {
    const auto& s = run.steps[i];
    const common::GroundPose& p = truth ? s.truth : s.estimate;
    if (s.t_s <= t_end + 1e-9 && std::isfinite(p.x_m) && std::isfinite(p.z_m)) steps.push_back(i);
  }
  std::string pts;
  for (const std::size_t k : decimate(steps.size())) {
    const auto& s = run.steps[steps[k]];
    const common::GroundPose& p = truth ? s.truth : s.estimate;
    fmt::format_to(std::back_inserter(pts), "{},{} ", px(v.X(p.x_m)), px(v.Y(p.z_m)));
  }
  return pts;
}

std::string top_view_svg(const PlanView& v, const RunRecord& run, const Snapshot& snap, int index) {
  std::string s = svg_open(v.width_px(), v.height_px(), "top view " + snap.caption);
  auto out = std::back_inserter(s);
  const double w = v.width_px() - 2 * v.margin;
  const double h = (v.zmax - v.zmin) * v.scale;
  fmt::format_to(out,
                 "<defs><clipPath id=\"plan-clip-{0}\"><rect x=\"{1}\" y=\"{1}\" width=\"{2}\" "
                 "height=\"{3}\"/></clipPath></defs>\n<rect x=\"{1}\" y=\"{1}\" width=\"{2}\" "
                 "height=\"{3}\" fill=\"#fcfcfc\" stroke=\"#333\" stroke-width=\"0.8\"/>\n"
                 "<g clip-path=\"url(#plan-clip-{0})\">\n",
                 index, px(v.margin), px(w), px(h));
  // Grid at the scale bar's length.
  const double grid = nice_length((v.xmax - v.xmin) / 5);
  for (double x = std::ceil(v.xmin / grid) * grid; x <= v.xmax; x += grid) {
    fmt::format_to(out,
                   "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#eee\" "
                   "stroke-width=\"0.6\"/>\n",
                   px(v.X(x)), px(v.Y(v.zmax)), px(v.Y(v.zmin)));
  }
  for (double z = std::ceil(v.zmin / grid) * grid; z <= v.zmax; z += grid) {
    fmt::format_to(out,
                   "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#eee\" "
                   "stroke-width=\"0.6\"/>\n",
                   px(v.X(v.xmax)), px(v.Y(z)), px(v.X(v.xmin)));
  }
  // Origin of W.
  fmt::format_to(out, "<circle cx=\"{}\" cy=\"{}\" r=\"2.5\" fill=\"none\" stroke=\"#999\"/>\n",
                 px(v.X(0)), px(v.Y(0)));
  // Scene outline.
  for (const auto& seg : run.scene_outline) {
    if (!std::isfinite(seg.x0_m + seg.z0_m + seg.x1_m + seg.z1_m)) continue;
    fmt::format_to(out,
                   "<line class=\"outline\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" "
                   "stroke=\"#999\" stroke-width=\"2\"/>\n",
                   px(v.X(seg.x0_m)), px(v.Y(seg.z0_m)), px(v.X(seg.x1_m)), px(v.Y(seg.z1_m)));
  }
  // Waypoints in plan order.
  if (!run.waypoints.empty()) {
    std::string pts;
    for (const auto& [x, z] : run.waypoints) {
      if (std::isfinite(x) && std::isfinite(z)) {
        fmt::format_to(std::back_inserter(pts), "{},{} ", px(v.X(x)), px(v.Y(z)));
      }
    }
    fmt::format_to(out,
                   "<polyline points=\"{}\" fill=\"none\" stroke=\"#b0b0b0\" "
                   "stroke-width=\"0.8\" stroke-dasharray=\"1 3\"/>\n",
                   pts);
    int n = 0;
    for (const auto& [x, z] : run.waypoints) {
      ++n;
      if (!std::isfinite(x) || !std::isfinite(z)) continue;
      fmt::format_to(out,
                     "<rect class=\"waypoint\" x=\"{}\" y=\"{}\" width=\"7\" height=\"7\" "
                     "fill=\"none\" stroke=\"#9467bd\" stroke-width=\"1.2\" transform=\"rotate(45 "
                     "{} {})\"/>\n<text x=\"{}\" y=\"{}\" fill=\"#9467bd\" "
                     "font-size=\"9\">W{}</text>\n",
                     px(v.X(x) - 3.5), px(v.Y(z) - 3.5), px(v.X(x)), px(v.Y(z)), px(v.X(x) + 6),
                     px(v.Y(z) - 5), n);
    }
  }
  // Trajectories up to the snapshot.
  fmt::format_to(out,
                 "<polyline class=\"traj-true\" points=\"{}\" fill=\"none\" stroke=\"#222\" "
                 "stroke-width=\"1.4\"/>\n<polyline class=\"traj-est\" points=\"{}\" "
                 "fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1.4\" "
                 "stroke-dasharray=\"5 3\"/>\n",
                 trajectory_points(v, run, snap.t_s, true),
                 trajectory_points(v, run, snap.t_s, false));
  // Features: 2-sigma ellipse of the ground-plane marginal, the estimate, a cross at the truth.
  for (const auto& f : snap.features) {
    const char* colour = kind_colour(f.kind);
    const auto& c = f.covariance;
    const std::string ell = ellipse_points(v, f.position.x(), f.position.z(), c(0, 0),
                                           0.5 * (c(0, 2) + c(2, 0)), c(2, 2));
    if (!ell.empty()) {
      fmt::format_to(out,
                     "<polygon class=\"ellipse\" points=\"{}\" fill=\"{}\" fill-opacity=\"0.08\" "
                     "stroke=\"{}\" stroke-width=\"0.9\"/>\n",
                     ell, colour, colour);
    }
    if (f.truth && std::isfinite(f.truth->x()) && std::isfinite(f.truth->z())) {
      const double tx = v.X(f.truth->x());
      const double ty = v.Y(f.truth->z());
      fmt::format_to(out,
                     "<path class=\"truth\" d=\"M{} {} L{} {} M{} {} L{} {}\" stroke=\"#000\" "
                     "stroke-width=\"1\"/>\n",
                     px(tx - 4), px(ty - 4), px(tx + 4), px(ty + 4), px(tx - 4), px(ty + 4),
                     px(tx + 4), px(ty - 4));
    }
    if (!std::isfinite(f.position.x()) || !std::isfinite(f.position.z())) continue;
    const double ex = v.X(f.position.x());
    const double ey = v.Y(f.position.z());
    if (f.kind == "known") {
      fmt::format_to(out,
                     "<rect class=\"feature known\" x=\"{}\" y=\"{}\" width=\"7\" height=\"7\" "
                     "fill=\"{}\"/>\n",
                     px(ex - 3.5), px(ey - 3.5), colour);
    } else if (f.kind == "prior") {
      fmt::format_to(out,
                     "<polygon class=\"feature prior\" points=\"{},{} {},{} {},{} {},{}\" "
                     "fill=\"{}\"/>\n",
                     px(ex), px(ey - 4.5), px(ex + 4.5), px(ey), px(ex), px(ey + 4.5), px(ex - 4.5),
                     px(ey), colour);
    } else {
      fmt::format_to(out, "<circle class=\"feature\" cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n",
                     px(ex), px(ey), colour);
    }
    fmt::format_to(out, "<text x=\"{}\" y=\"{}\" font-size=\"9\" fill=\"#333\">{}</text>\n",
                   px(ex + 5), px(ey - 4),
                   escape(f.label.empty() ? fmt::format("#{}", f.id) : f.label));
  }
  // Robots: the estimate's 2-sigma position ellipse, the estimated and the true robot.
  {
    const auto& p = snap.pose_covariance;
    const std::string ell = ellipse_points(v, snap.estimate.x_m, snap.estimate.z_m, p(0, 0),
                                           0.5 * (p(0, 1) + p(1, 0)), p(1, 1));
    if (!ell.empty()) {
      fmt::format_to(out,
                     "<polygon class=\"ellipse robot\" points=\"{}\" fill=\"none\" "
                     "stroke=\"#1f77b4\" stroke-width=\"0.9\" stroke-dasharray=\"3 2\"/>\n",
                     ell);
    }
  }
  s += robot_triangle(v, snap.truth, "#222", "#222");
  s += robot_triangle(v, snap.estimate, "none", "#1f77b4");
  s += "</g>\n";
  // Scale bar (bottom left) and the axes (bottom right).
  const double bar = nice_length((v.xmax - v.xmin) / 5);
  const double y = v.margin + h + 16;
  fmt::format_to(out,
                 "<path d=\"M{0} {1} L{0} {2} L{3} {2} L{3} {1}\" fill=\"none\" stroke=\"#000\" "
                 "stroke-width=\"1.5\"/>\n<text x=\"{4}\" y=\"{5}\">{6} m</text>\n",
                 px(v.margin), px(y - 4), px(y), px(v.margin + bar * v.scale),
                 px(v.margin + bar * v.scale + 5), px(y + 1), human(bar));
  const double ax = v.margin + w - 8;
  fmt::format_to(out,
                 "<path d=\"M{0} {1} L{0} {2} M{0} {1} L{3} {1}\" stroke=\"#000\" "
                 "stroke-width=\"1\" fill=\"none\"/>\n<path d=\"M{0} {2} l-3 6 l6 0 z M{3} {1} "
                 "l6 -3 l0 6 z\" fill=\"#000\"/>\n<text x=\"{4}\" y=\"{5}\">z</text>\n<text "
                 "x=\"{6}\" y=\"{7}\">x</text>\n",
                 px(ax), px(y), px(y - 22), px(ax - 22), px(ax - 10), px(y - 16), px(ax - 34),
                 px(y + 4));
  s += "</svg>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Figure 2: V_S traces

std::string volumes_svg(const RunRecord& run, const std::map<std::uint32_t, std::string>& names) {
  constexpr double kW = 900;
  constexpr double kH = 330;
  Frame f{.left = 64, .top = 12, .width = kW - 64 - 110, .height = kH - 12 - 40};
  const auto [t0, t1] = time_range(run);
  f.x0 = t0;
  f.x1 = t1;
  f.log_y = true;

  // Every feature's V_S while visible (a missing sample marks a gap); the value range.
  std::map<std::uint32_t, Series> traces;
  std::map<std::uint32_t, std::size_t> last_step;
  double vmin = std::numeric_limits<double>::infinity();
  double vmax = 0.0;
  const std::size_t n = run.steps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = run.steps[i].t_s;
    for (const auto& [id, vs] : run.steps[i].volumes) {
      if (!std::isfinite(vs) || !(vs > 0.0) || !std::isfinite(t)) continue;
      auto& tr = traces[id];
      const auto it = last_step.find(id);
      if (it != last_step.end() && it->second + 1 != i) {
        tr.t.push_back(t);
        tr.v.emplace_back(std::nullopt);
      }
      last_step[id] = i;
      tr.t.push_back(t);
      tr.v.emplace_back(vs);
      vmin = std::min(vmin, vs);
      vmax = std::max(vmax, vs);
    }
  }
  std::string s = svg_open(kW, kH, "V_S traces");
  if (!(vmin <= vmax)) {
    f.y0 = 1e-6;
    f.y1 = 1.0;
    svg_axes(s, f, "t [s]", "V_S");
    svg_message(s, f, "no V_S recorded");
    s += "</svg>\n";
    return s;
  }
  f.y0 = std::pow(10.0, std::floor(std::log10(vmin)));
  f.y1 = std::pow(10.0, std::ceil(std::log10(vmax)));
  if (f.y1 <= f.y0) f.y1 = f.y0 * 10;
  svg_axes(s, f, "t [s]", "V_S (log)");
  auto out = std::back_inserter(s);
  int legend_row = 0;
  for (const auto& [id, tr] : traces) {
    const char* colour = feature_colour(id);
    s += fmt::format("<g class=\"vs-trace\" data-feature=\"{}\">\n", id);
    svg_series(s, tr, f, colour, "", "vs-line");
    s += "</g>\n";
    if (legend_row < 24) {
      const double ly = f.top + 8 + 12.0 * legend_row;
      fmt::format_to(out,
                     "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"{3}\" "
                     "stroke-width=\"2\"/>\n<text x=\"{4}\" y=\"{5}\">{6}</text>\n",
                     px(f.right() + 8), px(ly), px(f.right() + 24), colour, px(f.right() + 28),
                     px(ly + 4), escape(name_of(names, id)));
    } else if (legend_row == 24) {
      fmt::format_to(out, "<text x=\"{}\" y=\"{}\">...</text>\n", px(f.right() + 8),
                     px(f.top + 8 + 12.0 * legend_row + 4));
    }
    ++legend_row;
  }
  // The fixated feature at each step: a dot on its trace, filled when measured.
  std::vector<std::pair<std::size_t, double>> dots;  // (step, V_S)
  for (std::size_t i = 0; i < n; ++i) {
    const auto& st = run.steps[i];
    if (!st.fixated || !std::isfinite(st.t_s)) continue;
    for (const auto& [id, vs] : st.volumes) {
      if (id == *st.fixated && std::isfinite(vs) && vs > 0.0) {
        dots.emplace_back(i, vs);
        break;
      }
    }
  }
  s += "<g class=\"fixated\">\n";
  for (const std::size_t k : decimate(dots.size())) {
    const auto& [i, vs] = dots[k];
    const auto& st = run.steps[i];
    const char* colour = feature_colour(*st.fixated);
    fmt::format_to(out,
                   "<circle cx=\"{}\" cy=\"{}\" r=\"2.2\" fill=\"{}\" stroke=\"{}\" "
                   "stroke-width=\"0.8\"/>\n",
                   px(f.X(st.t_s)), px(f.Y(vs)), st.measured ? colour : "#fff", colour);
  }
  s += "</g>\n</svg>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Figure 3: fixation timeline

std::string timeline_svg(const RunRecord& run, const std::map<std::uint32_t, std::string>& names) {
  std::set<std::uint32_t> ids;
  for (const auto& st : run.steps) {
    if (st.fixated) ids.insert(*st.fixated);
    for (const auto& [id, vs] : st.volumes)
      ids.insert(id);
  }
  const double row_h =
      ids.empty() ? 16.0 : std::clamp(360.0 / static_cast<double>(ids.size()), 5.0, 16.0);
  constexpr double kW = 900;
  const double plot_h = std::max(row_h * static_cast<double>(ids.size()), 40.0);
  const double kH = plot_h + 12 + 40;
  Frame f{.left = 90, .top = 12, .width = kW - 90 - 110, .height = plot_h};
  const auto [t0, t1] = time_range(run);
  f.x0 = t0;
  f.x1 = t1;
  f.y0 = 0;
  f.y1 = 1;
  std::string s = svg_open(kW, kH, "fixation timeline");
  svg_time_axis(s, f, "t [s]");
  auto out = std::back_inserter(s);
  // Legend.
  fmt::format_to(out,
                 "<rect x=\"{0}\" y=\"{1}\" width=\"12\" height=\"8\" fill=\"#1f77b4\"/>\n"
                 "<text x=\"{2}\" y=\"{3}\">measured</text>\n<rect x=\"{0}\" y=\"{4}\" "
                 "width=\"12\" height=\"5\" fill=\"#d62728\"/>\n<text x=\"{2}\" "
                 "y=\"{5}\">failed</text>\n",
                 px(f.right() + 8), px(f.top + 2), px(f.right() + 24), px(f.top + 10),
                 px(f.top + 18), px(f.top + 24));
  if (ids.empty()) {
    svg_message(s, f, "no fixations recorded");
    s += "</svg>\n";
    return s;
  }
  // Rows, and the fixated intervals binned to pixel columns so the figure stays small.
  const auto cols = static_cast<std::size_t>(f.width);
  std::map<std::uint32_t, std::size_t> row_of;
  for (const auto id : ids) {
    const std::size_t r = row_of.size();
    row_of[id] = r;
    const double y = f.top + row_h * static_cast<double>(r);
    if (r % 2 == 1) {
      fmt::format_to(out, "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#f4f4f4\"/>\n",
                     px(f.left), px(y), px(f.width), px(row_h));
    }
    if (row_h >= 7.0) {
      fmt::format_to(out,
                     "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"{}\">{}</text>\n",
                     px(f.left - 4), px(y + row_h * 0.75), px(std::min(row_h - 1, 11.0)),
                     escape(name_of(names, id)));
    }
  }
  std::vector<std::vector<char>> measured(ids.size(), std::vector<char>(cols, 0));
  std::vector<std::vector<char>> failed(ids.size(), std::vector<char>(cols, 0));
  auto column = [&](double t) {
    const double c = (t - f.x0) / (f.x1 - f.x0) * static_cast<double>(cols);
    return static_cast<std::size_t>(std::clamp(c, 0.0, static_cast<double>(cols - 1)));
  };
  const std::size_t n = run.steps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& st = run.steps[i];
    if (!st.fixated || !std::isfinite(st.t_s)) continue;
    double t_next = st.t_s;
    if (i + 1 < n && std::isfinite(run.steps[i + 1].t_s)) {
      t_next = run.steps[i + 1].t_s;
    } else if (i > 0 && std::isfinite(run.steps[i - 1].t_s)) {
      t_next = st.t_s + (st.t_s - run.steps[i - 1].t_s);
    }
    const std::size_t c0 = column(st.t_s);
    const std::size_t c1 = std::max(c0 + 1, column(t_next));
    auto& row = (st.measured ? measured : failed)[row_of.at(*st.fixated)];
    for (std::size_t c = c0; c < c1 && c < cols; ++c)
      row[c] = 1;
  }
  const double col_w = f.width / static_cast<double>(cols);
  auto bars = [&](const std::vector<char>& row, double y, double h, const char* colour,
                  const char* css) {
    for (std::size_t c = 0; c < cols;) {
      if (!row[c]) {
        ++c;
        continue;
      }
      std::size_t e = c;
      while (e < cols && row[e])
        ++e;
      fmt::format_to(out,
                     "<rect class=\"{}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
                     "fill=\"{}\"/>\n",
                     css, px(f.left + col_w * static_cast<double>(c)), px(y),
                     px(col_w * static_cast<double>(e - c)), px(h), colour);
      c = e;
    }
  };
  for (const auto& [id, r] : row_of) {
    const double y = f.top + row_h * static_cast<double>(r);
    bars(measured[r], y + row_h * 0.1, row_h * 0.55, "#1f77b4", "fix-measured");
    bars(failed[r], y + row_h * 0.6, row_h * 0.32, "#d62728", "fix-failed");
  }
  s += "</svg>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Figure 4: errors with their 2-sigma bounds

std::string errors_svg(const RunRecord& run) {
  constexpr double kW = 900;
  constexpr double kPanel = 190;
  constexpr double kH = 12 + kPanel + 30 + kPanel + 40;
  const auto [t0, t1] = time_range(run);
  const std::size_t n = run.steps.size();
  Series err, bound, herr, hplus, hminus;
  for (Series* se : {&err, &bound, &herr, &hplus, &hminus}) {
    se->t.resize(n);
    se->v.resize(n);
  }
  constexpr double kDeg = 180.0 / kPi;
  double pmax = 0.0;
  double hmax = 0.0;
  auto keep = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& st = run.steps[i];
    const auto& p = st.pose_covariance;
    for (Series* se : {&err, &bound, &herr, &hplus, &hminus})
      se->t[i] = st.t_s;
    err.v[i] = keep(position_error(st.truth, st.estimate));
    bound.v[i] = keep(two_sigma_major(p(0, 0), 0.5 * (p(0, 1) + p(1, 0)), p(1, 1)));
    herr.v[i] = keep(heading_error(st.truth, st.estimate) * kDeg);
    const double hs = 2.0 * std::sqrt(std::max(p(2, 2), 0.0)) * kDeg;
    hplus.v[i] = keep(hs);
    hminus.v[i] = keep(-hs);
    if (err.v[i]) pmax = std::max(pmax, *err.v[i]);
    if (bound.v[i]) pmax = std::max(pmax, *bound.v[i]);
    if (herr.v[i]) hmax = std::max(hmax, std::abs(*herr.v[i]));
    if (hplus.v[i]) hmax = std::max(hmax, *hplus.v[i]);
  }
  Frame fp{.left = 64, .top = 12, .width = kW - 64 - 150, .height = kPanel};
  fp.x0 = t0;
  fp.x1 = t1;
  fp.y0 = 0.0;
  fp.y1 = pmax > 0.0 ? pmax * 1.1 : 1.0;
  Frame fh = fp;
  fh.top = fp.bottom() + 30;
  fh.y1 = hmax > 0.0 ? std::min(hmax * 1.1, 180.0) : 1.0;
  fh.y0 = -fh.y1;
  std::string s = svg_open(kW, kH, "errors against time");
  svg_axes(s, fp, "", "position error [m]");
  svg_axes(s, fh, "t [s]", "heading error [deg]");
  if (n == 0) {
    svg_message(s, fp, "no steps recorded");
    svg_message(s, fh, "no steps recorded");
  } else {
    s += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#999\" "
        "stroke-width=\"0.8\"/>\n",
        px(fh.left), px(fh.Y(0.0)), px(fh.right()));
    svg_series(s, bound, fp, "#d62728", "5 3", "bound");
    svg_series(s, err, fp, "#1f77b4", "", "error");
    svg_series(s, hplus, fh, "#d62728", "5 3", "bound");
    svg_series(s, hminus, fh, "#d62728", "5 3", "bound");
    svg_series(s, herr, fh, "#1f77b4", "", "error");
  }
  auto out = std::back_inserter(s);
  for (const Frame* f : {&fp, &fh}) {
    fmt::format_to(out,
                   "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#1f77b4\" "
                   "stroke-width=\"1.5\"/>\n<text x=\"{3}\" y=\"{4}\">truth &#8722; "
                   "estimate</text>\n<line x1=\"{0}\" y1=\"{5}\" x2=\"{2}\" y2=\"{5}\" "
                   "stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>\n<text "
                   "x=\"{3}\" y=\"{6}\">2&#963; bound</text>\n",
                   px(f->right() + 8), px(f->top + 10), px(f->right() + 28), px(f->right() + 32),
                   px(f->top + 14), px(f->top + 26), px(f->top + 30));
  }
  s += "</svg>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Figure 5: the table

std::string metrics_table(const Metrics& m, const RunRecord& run) {
  struct Row {
    std::string name, value, unit;
  };
  auto count = [](std::uint64_t v) { return fmt::format("{}", v); };
  const std::vector<Row> rows = {
      {"final_position_error_m", human(m.final_position_error_m), "m"},
      {"final_heading_error_rad",
       std::isfinite(m.final_heading_error_rad)
           ? fmt::format("{} ({} deg)", human(m.final_heading_error_rad),
                         human(m.final_heading_error_rad * 180.0 / kPi))
           : human(m.final_heading_error_rad),
       "rad"},
      {"max_position_error_m", human(m.max_position_error_m), "m"},
      {"mean_robot_nees", human(m.mean_robot_nees), ""},
      {"robot_nees_bound_95", human(m.robot_nees_bound_95), ""},
      {"robot_nees_inside_95", human(m.robot_nees_inside_95), "of the steps"},
      {"nees_steps", count(m.nees_steps), "steps"},
      {"features_initialised", count(m.features_initialised), ""},
      {"features_deleted", count(m.features_deleted), ""},
      {"measurements", count(m.measurements), ""},
      {"failed_measurements", count(run.failed_measurements), ""},
      {"fixation_switches", count(m.fixation_switches), ""},
      {"sim_time_s", human(m.sim_time_s, 6), "s"},
      {"wall_time_s", human(m.wall_time_s, 6), "s"},
      {"real_time_factor", human(m.real_time_factor), ""},
  };
  std::string s = "<table>\n<tr><th>metric</th><th>value</th><th>unit</th></tr>\n";
  auto out = std::back_inserter(s);
  for (const auto& r : rows) {
    fmt::format_to(out, "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>\n", escape(r.name),
                   escape(r.value), escape(r.unit));
  }
  for (const auto& [name, v] : m.extra) {
    fmt::format_to(out, "<tr><td><code>{}</code></td><td>{}</td><td></td></tr>\n", escape(name),
                   human(v, 6));
  }
  s += "</table>\n";
  return s;
}

}  // namespace

using namespace detail;

void write_report_html(const Metrics& m, const RunRecord& run, const fs::path& file) {
  const auto names = feature_names(run);
  std::string h;
  auto out = std::back_inserter(h);
  fmt::format_to(out,
                 "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                 "<title>Vergence run: {0}</title>\n<style>\n"
                 "body{{font-family:sans-serif;margin:1.5em auto;max-width:940px;color:#222}}\n"
                 "figure{{margin:1em 0}} figcaption{{font-size:0.9em;color:#444}}\n"
                 "table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:2px "
                 "8px;text-align:left}}\n.views{{display:flex;flex-wrap:wrap;gap:1em}}\n"
                 "</style>\n</head>\n<body>\n<h1>Vergence run: {0}</h1>\n",
                 escape(run.scenario));
  const bool nees_ok = std::isfinite(m.mean_robot_nees) && std::isfinite(m.robot_nees_bound_95) &&
                       m.mean_robot_nees <= m.robot_nees_bound_95;
  fmt::format_to(out,
                 "<p>seed {} &middot; {} steps &middot; simulated {} s in {} s (real-time "
                 "factor {}) &middot; final error {} m, {} deg &middot; mean robot NEES {} "
                 "against the 95 % bound {} ({})</p>\n",
                 run.seed, run.steps.size(), human(m.sim_time_s), human(m.wall_time_s),
                 human(m.real_time_factor), human(m.final_position_error_m),
                 human(m.final_heading_error_rad * 180.0 / kPi), human(m.mean_robot_nees),
                 human(m.robot_nees_bound_95),
                 m.nees_steps == 0 ? "no usable covariance"
                 : nees_ok         ? "inside"
                                   : "OUTSIDE");

  // (1) top views.
  h += "<h2>Top views</h2>\n<div class=\"views\">\n";
  const PlanView view = plan_view(run);
  std::vector<Snapshot> snaps = run.snapshots;
  if (snaps.empty() && (!run.steps.empty() || !run.final_map.empty())) {
    Snapshot last;
    last.caption = "end of run (no snapshots recorded)";
    if (!run.steps.empty()) {
      last.t_s = run.steps.back().t_s;
      last.truth = run.steps.back().truth;
      last.estimate = run.steps.back().estimate;
      last.pose_covariance = run.steps.back().pose_covariance;
    }
    last.features = run.final_map;
    snaps.push_back(std::move(last));
  }
  int index = 0;
  for (const auto& snap : snaps) {
    fmt::format_to(out, "<figure class=\"top-view\">\n{}<figcaption>{} (t = {} s)</figcaption>\n",
                   top_view_svg(view, run, snap, index++), escape(snap.caption), human(snap.t_s));
    h += "</figure>\n";
  }
  if (snaps.empty()) h += "<p>No snapshots and no steps recorded.</p>\n";
  h += "</div>\n<p class=\"caption\">Plan view seen from above: z up the page and <b>+x to the "
       "LEFT</b> (W's x axis points left, y out of the page), equal scale, grid at the scale "
       "bar's length, the origin of W as a small grey circle. Grey: scene outline; violet "
       "diamonds: waypoints in plan order; black solid: true trajectory up to the snapshot, blue "
       "dashed: estimated; filled black triangle: true robot, hollow blue triangle: estimated "
       "robot with its 2&#963; position ellipse (dashed). Features at their estimates with the "
       "2&#963; ellipse of the ground-plane (x, z) marginal of their covariance: blue circles "
       "estimated, orange diamonds prior, green squares known; a black cross at the true "
       "position where the simulation knows it.</p>\n";

  // (2) V_S traces.
  fmt::format_to(out,
                 "<h2>V<sub>S</sub> of the visible features</h2>\n<figure>\n{}<figcaption>V_S of "
                 "each feature while visible (log scale), one line per feature; dots mark the "
                 "feature fixated at each step (filled: measured, hollow: search "
                 "failed).</figcaption>\n</figure>\n",
                 volumes_svg(run, names));
  // (3) Fixation timeline.
  fmt::format_to(out,
                 "<h2>Fixation timeline</h2>\n<figure>\n{}<figcaption>One row per feature; "
                 "bars where it was fixated: blue measured, red the search found nothing or was "
                 "gated out. {} fixation switches.</figcaption>\n</figure>\n",
                 timeline_svg(run, names), m.fixation_switches);
  // (4) Errors.
  fmt::format_to(out,
                 "<h2>Robot error</h2>\n<figure>\n{}<figcaption>Top: position error |truth "
                 "&#8722; estimate| on the ground plane with its 2&#963; bound (2 sqrt of the "
                 "largest eigenvalue of the 2x2 position covariance). Bottom: heading error "
                 "(wrapped) in degrees with &#177;2&#963;.</figcaption>\n</figure>\n",
                 errors_svg(run));
  // (5) Metrics.
  h += "<h2>Metrics</h2>\n";
  h += metrics_table(m, run);
  h += "<p class=\"caption\">robot_nees_bound_95: upper end of the two-sided 95 % interval of "
       "the mean NEES over nees_steps steps, chi2inv(0.975, 3n)/n (Wilson&#8211;Hilferty). The "
       "same numbers are in metrics.json.</p>\n</body>\n</html>\n";
  write_file(file, [&](std::ostream& o) { o << h; });
}

}  // namespace vergence::report
