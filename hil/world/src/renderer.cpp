#include "vergence/world/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vergence::world {

namespace {

bool same(const Intrinsics& a, const Intrinsics& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx_px == b.fx_px &&
         a.fy_px == b.fy_px && a.cx_px == b.cx_px && a.cy_px == b.cy_px && a.k1 == b.k1 &&
         a.k2 == b.k2;
}

// Normalised undistorted -> pixel with the radial model.
// Projects a normalised point for the outline of a quad (the pixels inside are then tested
// exactly through the ray table). The radial model r (1 + k1 r^2 + k2 r^4) only holds inside the
// field of view: far outside it (points near the clipping plane have r of 20 and more) it
// folds back, so beyond twice the image corner's radius the factor is frozen at its value
// there, which keeps the projection monotonic and the outline outside the image.
Eigen::Vector2d to_pixel(const Intrinsics& in, bool distorted, double x, double y) {
  double f = 1.0;
  if (distorted) {
    const double cx = std::max(in.cx_px, in.width_px - in.cx_px) / in.fx_px;
    const double cy = std::max(in.cy_px, in.height_px - in.cy_px) / in.fy_px;
    const double r2_limit = 4.0 * (cx * cx + cy * cy);
    const double r2 = std::min(x * x + y * y, r2_limit);
    f = std::max(1.0 + in.k1 * r2 + in.k2 * r2 * r2, 0.1);
  }
  return {in.fx_px * x * f + in.cx_px, in.fy_px * y * f + in.cy_px};
}

// Clips a convex polygon (camera frame) to z >= near.
std::vector<Eigen::Vector3d> clip_near(const std::vector<Eigen::Vector3d>& poly, double near) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
    const bool ain = a.z() >= near;
    const bool bin = b.z() >= near;
    if (ain) out.push_back(a);
    if (ain != bin) {
      const double t = (near - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

}  // namespace

Renderer::Renderer(const Scene& scene, RenderOptions options)
    : scene_(scene), options_(options), rng_(options.seed) {}

const Renderer::RayTable& Renderer::rays_for(const Intrinsics& in) {
  for (const auto& t : ray_tables_) {
    if (same(t.intrinsics, in)) return t;
  }
  RayTable t;
  t.intrinsics = in;
  t.distorted = options_.distortion && (in.k1 != 0.0 || in.k2 != 0.0);
  t.rays.create(in.height_px, in.width_px, CV_32FC2);
  for (int v = 0; v < in.height_px; ++v) {
    auto* row = t.rays.ptr<cv::Vec2f>(v);
    for (int u = 0; u < in.width_px; ++u) {
      const double xd = (u - in.cx_px) / in.fx_px;
      const double yd = (v - in.cy_px) / in.fy_px;
      double x = xd;
      double y = yd;
      if (t.distorted) {
        // Invert r_d = r (1 + k1 r^2 + k2 r^4) by fixed-point iteration.
        for (int it = 0; it < 30; ++it) {
          const double r2 = x * x + y * y;
          const double f = 1.0 + in.k1 * r2 + in.k2 * r2 * r2;
          x = xd / f;
          y = yd / f;
        }
      }
      row[u] = cv::Vec2f(static_cast<float>(x), static_cast<float>(y));
    }
  }
  ray_tables_.push_back(std::move(t));
  return ray_tables_.back();
}

void Renderer::draw_quad(const Quad& q, const Eigen::Isometry3d& world_to_cam, const RayTable& rays,
                         cv::Mat& shade) {
  const Intrinsics& in = rays.intrinsics;
  const Eigen::Vector3d o = world_to_cam * q.origin;
  const Eigen::Matrix3d R = world_to_cam.linear();
  const Eigen::Vector3d u = R * q.u;
  const Eigen::Vector3d v = R * q.v;
  const std::vector<Eigen::Vector3d> poly =
      clip_near({o, o + u, o + u + v, o + v}, options_.near_m);
  if (poly.size() < 3) return;
  // Outline of the projection in pixels (edges sampled when the image is distorted), then the
  // span of columns it covers on each row (the outline is convex, or nearly so for the mild
  // distortion simulated; a one-pixel margin covers the difference).
  std::vector<Eigen::Vector2d> outline;
  const int samples = rays.distorted ? 16 : 1;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
    for (int k = 0; k < samples; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / samples);
      outline.push_back(to_pixel(in, rays.distorted, p.x() / p.z(), p.y() / p.z()));
    }
  }
  double ymin = std::numeric_limits<double>::max();
  double ymax = -ymin;
  for (const auto& p : outline) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  const int v0 = std::max(0, static_cast<int>(std::floor(ymin)) - 1);
  const int v1 = std::min(in.height_px - 1, static_cast<int>(std::ceil(ymax)) + 1);
  if (v0 > v1) return;

  const double ul = q.u.norm();
  const double vl = q.v.norm();
  const Eigen::Vector3d uh = u / ul;
  const Eigen::Vector3d vh = v / vl;
  const Eigen::Vector3d n = uh.cross(vh);
  // Per pixel in single precision: plane n.X = c0, coordinates along u and v from the origin.
  const float nx = static_cast<float>(n.x());
  const float ny = static_cast<float>(n.y());
  const float nz = static_cast<float>(n.z());
  const float c0 = static_cast<float>(n.dot(o));
  const float ux = static_cast<float>(uh.x());
  const float uy = static_cast<float>(uh.y());
  const float uz = static_cast<float>(uh.z());
  const float vx = static_cast<float>(vh.x());
  const float vy = static_cast<float>(vh.y());
  const float vz = static_cast<float>(vh.z());
  const float ou = static_cast<float>(uh.dot(o));
  const float ov = static_cast<float>(vh.dot(o));
  const float ulf = static_cast<float>(ul);
  const float vlf = static_cast<float>(vl);
  const Texture& tex = scene_.textures[static_cast<std::size_t>(q.texture)];
  const float footprint_per_m = static_cast<float>(tex.texels_per_m() / in.fx_px);
  const float near = static_cast<float>(options_.near_m);
  const float bright = static_cast<float>(q.brightness);
  // Columns where the outline crosses each row, sampled at the row's centre +- 0.5: the
  // crossings of every edge with the lines y = j + 0.5 (j = v0 - 1 .. v1), and the outline's
  // points within half a pixel of each row centre. Each edge visits only the lines it spans,
  // rather than every row testing every edge; the values, and so their minimum and maximum,
  // are the same.
  const std::size_t m = outline.size();
  const int rows = v1 - v0 + 1;
  constexpr double kNone = std::numeric_limits<double>::max();
  // line_lo[k], line_hi[k]: the crossings of the line y = v0 - 1 + k + 0.5, k = 0 .. rows.
  line_lo_.assign(static_cast<std::size_t>(rows) + 1, kNone);
  line_hi_.assign(static_cast<std::size_t>(rows) + 1, -kNone);
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector2d& a = outline[i];
    const Eigen::Vector2d& b = outline[i + 1 == m ? 0 : i + 1];
    const double lo = std::min(a.y(), b.y());
    const double hi = std::max(a.y(), b.y());
    // Candidate lines with a margin of one; the exact test below decides.
    const int k0 = std::max(0, static_cast<int>(std::floor(lo)) - v0 - 1);
    const int k1 = std::min(rows, static_cast<int>(std::ceil(hi)) - v0 + 1);
    const double dy = b.y() - a.y();
    for (int k = k0; k <= k1; ++k) {
      const double yy = (v0 - 1 + k) + 0.5;
      if ((a.y() <= yy && b.y() >= yy) || (b.y() <= yy && a.y() >= yy)) {
        const double x = std::abs(dy) < 1e-12 ? std::min(a.x(), b.x())
                                              : a.x() + (yy - a.y()) / dy * (b.x() - a.x());
        const double x2 = std::abs(dy) < 1e-12 ? std::max(a.x(), b.x()) : x;
        auto& l = line_lo_[static_cast<std::size_t>(k)];
        auto& h = line_hi_[static_cast<std::size_t>(k)];
        l = std::min(l, x);
        h = std::max(h, x2);
      }
    }
  }
  // row_lo[r], row_hi[r]: row y = v0 + r, from its two lines and the points near its centre.
  row_lo_.resize(static_cast<std::size_t>(rows));
  row_hi_.resize(static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const auto k = static_cast<std::size_t>(r);
    row_lo_[k] = std::min(line_lo_[k], line_lo_[k + 1]);
    row_hi_[k] = std::max(line_hi_[k], line_hi_[k + 1]);
  }
  for (const auto& p : outline) {
    const int c = static_cast<int>(std::floor(p.y()));
    for (int y = std::max(v0, c - 1); y <= std::min(v1, c + 2); ++y) {
      if (std::abs(p.y() - y) <= 0.5) {
        const auto k = static_cast<std::size_t>(y - v0);
        row_lo_[k] = std::min(row_lo_[k], p.x());
        row_hi_[k] = std::max(row_hi_[k], p.x());
      }
    }
  }
  for (int y = v0; y <= v1; ++y) {
    const double xmin = row_lo_[static_cast<std::size_t>(y - v0)];
    const double xmax = row_hi_[static_cast<std::size_t>(y - v0)];
    if (xmin > xmax) continue;
    const int u0 = std::max(0, static_cast<int>(std::floor(xmin)) - 1);
    const int u1 = std::min(in.width_px - 1, static_cast<int>(std::ceil(xmax)) + 1);
    const auto* ray = rays.rays.ptr<cv::Vec2f>(y);
    float* zrow = depth_.ptr<float>(y);
    float* srow = shade.ptr<float>(y);
    for (int x = u0; x <= u1; ++x) {
      const float dx = ray[x][0];
      const float dy = ray[x][1];
      // Ray (dx, dy, 1) meets the plane n.X = c0 at depth t.
      const float nd = nx * dx + ny * dy + nz;
      if (std::abs(nd) < 1e-9f) continue;
      const float t = c0 / nd;
      if (t <= near || t >= zrow[x]) continue;
      const float s = t * (ux * dx + uy * dy + uz) - ou;
      if (s < 0.0f || s > ulf) continue;
      const float r = t * (vx * dx + vy * dy + vz) - ov;
      if (r < 0.0f || r > vlf) continue;
      zrow[x] = t;
      srow[x] = bright * tex.sample(s, r, t * footprint_per_m);
    }
  }
}

cv::Mat Renderer::render(const Eigen::Isometry3d& camera_in_world, const Intrinsics& intrinsics,
                         double t_s) {
  const RayTable& rays = rays_for(intrinsics);
  const Eigen::Isometry3d world_to_cam = camera_in_world.inverse();
  depth_.create(intrinsics.height_px, intrinsics.width_px, CV_32F);
  depth_.setTo(cv::Scalar(std::numeric_limits<double>::infinity()));
  cv::Mat shade(intrinsics.height_px, intrinsics.width_px, CV_32F, cv::Scalar(scene_.background));
  // Movers first in the list so the nearest things tend to be drawn early (fewer shadings).
  std::vector<Quad> dynamic;
  for (const auto& m : scene_.movers) {
    const auto f = m.faces_at(t_s);
    dynamic.insert(dynamic.end(), f.begin(), f.end());
  }
  // Front to back by the distance of each quad's centre: the depth test then rejects most of
  // the hidden pixels before they are shaded.
  std::vector<std::pair<double, const Quad*>> order;
  order.reserve(scene_.quads.size() + dynamic.size());
  const Eigen::Vector3d eye = camera_in_world.translation();
  const std::vector<Quad>* lists[] = {&dynamic, &scene_.quads};
  for (const auto* list : lists) {
    for (const auto& q : *list) {
      const Eigen::Vector3d c = q.origin + 0.5 * (q.u + q.v);
      order.emplace_back((c - eye).squaredNorm(), &q);
    }
  }
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [d2, q] : order)
    draw_quad(*q, world_to_cam, rays, shade);
  if (options_.noise_sigma > 0.0) {
    cv::Mat noise(shade.size(), CV_32F);
    rng_.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
    shade += noise;
  }
  cv::Mat out;
  shade.convertTo(out, CV_8U);  // rounds and saturates to 0..255
  return out;
}

StereoImages Renderer::render_stereo(const HeadRig& rig, const GroundPose& robot,
                                     const RigJoints& q, double t_s) {
  const Eigen::Isometry3d w = robot.transform();
  StereoImages s;
  s.left = render(w * rig.left_in_robot(q), rig.left, t_s);
  s.right = render(w * rig.right_in_robot(q), rig.right, t_s);
  return s;
}

}  // namespace vergence::world
