// The SVG kit of report.html's figures (detail.hpp): text, numbers and ticks, colours, frames,
// axes and polylines.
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

namespace vergence::report::detail {

std::string escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A pixel coordinate as text; never "nan" or "inf".
std::string px(double v) {
  if (!std::isfinite(v)) v = 0.0;
  v = std::clamp(v, -1e6, 1e6);
  std::string s = fmt::format("{:.1f}", v);
  if (s == "-0.0") s = "0.0";
  return s;
}

// A number for people (tables, tick labels); "n/a" when undefined.
std::string human(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  return fmt::format("{:.{}g}", v, digits);
}

// Indices 0..n-1 thinned to at most max_points, always keeping the first and the last.
std::vector<std::size_t> decimate(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> idx;
  if (n == 0) return idx;
  const std::size_t stride = n <= max_points ? 1 : (n - 1 + max_points - 2) / (max_points - 1);
  for (std::size_t i = 0; i < n; i += stride)
    idx.push_back(i);
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

// "Nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + step * 1e-9 && ticks.size() < 50; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

// A nice length (1, 2, 5 x 10^k) near target.
double nice_length(double target) {
  if (!(target > 0.0) || !std::isfinite(target)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(target)));
  double best = mag;
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * mag <= target) best = m * mag;
  }
  return best;
}

const char* feature_colour(std::uint32_t id) {
  static constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                             "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kPalette[id % std::size(kPalette)];
}

const char* kind_colour(const std::string& kind) {
  if (kind == "known") return "#2ca02c";
  if (kind == "prior") return "#ff7f0e";
  return "#1f77b4";
}

std::string svg_open(double w, double h, std::string_view label) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" role=\"img\" aria-label=\"{2}\" font-family=\"sans-serif\" font-size=\"11\">\n",
      px(w), px(h), escape(label));
}

void svg_message(std::string& s, const Frame& f, std::string_view text) {
  fmt::format_to(std::back_inserter(s),
                 "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"#666\">{}</text>\n",
                 px(f.left + f.width / 2), px(f.top + f.height / 2), escape(text));
}

// Axes box, time ticks at the bottom (labelled when time_labels) and the x title.
void svg_time_axis(std::string& s, const Frame& f, std::string_view x_title, bool time_labels) {
  auto out = std::back_inserter(s);
  fmt::format_to(out,
                 "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" "
                 "stroke=\"#333\" stroke-width=\"0.8\"/>\n",
                 px(f.left), px(f.top), px(f.width), px(f.height));
  for (const double t : nice_ticks(f.x0, f.x1)) {
    const double x = f.X(t);
    fmt::format_to(out,
                   "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#ddd\" "
                   "stroke-width=\"0.6\"/>\n",
                   px(x), px(f.top), px(f.bottom()));
    if (time_labels) {
      fmt::format_to(out, "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(x),
                     px(f.bottom() + 13), human(t));
    }
  }
  if (!x_title.empty()) {
    fmt::format_to(out, "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                   px(f.left + f.width / 2), px(f.bottom() + 28), escape(x_title));
  }
}

// The time axis, value ticks on the left (log or linear) and the y title.
void svg_axes(std::string& s, const Frame& f, std::string_view x_title, std::string_view y_title,
              bool time_labels) {
  svg_time_axis(s, f, x_title, time_labels);
  auto out = std::back_inserter(s);
  if (f.log_y) {
    const int d0 = static_cast<int>(std::floor(std::log10(f.y0) + 1e-9));
    const int d1 = static_cast<int>(std::ceil(std::log10(f.y1) - 1e-9));
    const int every = std::max(1, (d1 - d0 + 9) / 10);  // at most about ten labels
    for (int d = d0; d <= d1; d += every) {
      const double v = std::pow(10.0, d);
      if (v < f.y0 * (1 - 1e-9) || v > f.y1 * (1 + 1e-9)) continue;
      const double y = f.Y(v);
      fmt::format_to(out,
                     "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#ddd\" "
                     "stroke-width=\"0.6\"/>\n<text x=\"{3}\" y=\"{4}\" "
                     "text-anchor=\"end\">1e{5}</text>\n",
                     px(f.left), px(y), px(f.right()), px(f.left - 4), px(y + 4), d);
    }
  } else {
    for (const double v : nice_ticks(f.y0, f.y1, 5)) {
      const double y = f.Y(v);
      fmt::format_to(out,
                     "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#ddd\" "
                     "stroke-width=\"0.6\"/>\n<text x=\"{3}\" y=\"{4}\" "
                     "text-anchor=\"end\">{5}</text>\n",
                     px(f.left), px(y), px(f.right()), px(f.left - 4), px(y + 4), human(v));
    }
  }
  if (!y_title.empty()) {
    const double x = f.left - 44;
    const double y = f.top + f.height / 2;
    fmt::format_to(out,
                   "<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(-90 {0} "
                   "{1})\">{2}</text>\n",
                   px(x), px(y), escape(y_title));
  }
}

std::string path_data(const Series& series, const Frame& f) {
  std::string d;
  auto out = std::back_inserter(d);
  const auto idx = decimate(series.t.size());
  bool pen_down = false;
  std::size_t prev = 0;
  for (const std::size_t i : idx) {
    // A missing sample anywhere between the previous kept one and this one breaks the line.
    bool gap = false;
    for (std::size_t j = prev + 1; j < i && !gap; ++j)
      gap = !series.v[j].has_value();
    prev = i;
    const auto& v = series.v[i];
    if (!v || !std::isfinite(*v) || !std::isfinite(series.t[i]) || (f.log_y && !(*v > 0.0))) {
      pen_down = false;
      continue;
    }
    if (gap) pen_down = false;
    // Values beyond the range (a bound wider than the plot) run along its edge.
    const double y = std::clamp(f.Y(*v), f.top, f.bottom());
    fmt::format_to(out, "{}{} {} ", pen_down ? "L" : "M", px(f.X(series.t[i])), px(y));
    if (!pen_down) fmt::format_to(out, "l0 0 ");  // a lone sample still shows as a dot
    pen_down = true;
  }
  return d;
}

void svg_series(std::string& s, const Series& series, const Frame& f, std::string_view colour,
                std::string_view dash, std::string_view css_class) {
  const std::string d = path_data(series, f);
  if (d.empty()) return;
  fmt::format_to(std::back_inserter(s),
                 "<path class=\"{}\" d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.3\" "
                 "stroke-linejoin=\"round\" stroke-linecap=\"round\"{}/>\n",
                 css_class, d, colour,
                 dash.empty() ? std::string() : fmt::format(" stroke-dasharray=\"{}\"", dash));
}

}  // namespace vergence::report::detail
