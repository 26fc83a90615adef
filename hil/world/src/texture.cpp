#include "vergence/world/texture.hpp"

#include "vergence/world/error.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

namespace vergence::world {

namespace {

int texels(double metres, double per_m) {
  return std::clamp(static_cast<int>(std::lround(metres * per_m)), 4, 4096);
}

// Multi-octave value noise: random grids at sizes feature_m, feature_m/2, ... upsampled with
// bicubic interpolation and summed, then scaled to the requested mean and SD. Tiles wrap
// because each octave's grid is copied around its border before resizing.
cv::Mat value_noise(const TextureSpec& s, int n) {
  cv::RNG rng(s.seed);
  cv::Mat acc(n, n, CV_32F, cv::Scalar(0));
  double amp = 1.0;
  for (double f = s.feature_m; f * s.texels_per_m >= 2.0; f /= 2.0) {
    const int cells = std::max(2, static_cast<int>(std::lround(s.tile_m / f)));
    cv::Mat grid(cells, cells, CV_32F);
    rng.fill(grid, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat wrapped;
    cv::copyMakeBorder(grid, wrapped, 2, 2, 2, 2, cv::BORDER_WRAP);
    cv::Mat up;
    const double scale = static_cast<double>(n) / cells;
    cv::resize(wrapped, up, cv::Size(), scale, scale, cv::INTER_CUBIC);
    const int off = static_cast<int>(std::lround(2 * scale));
    acc += amp * up(cv::Rect(off, off, n, n));
    amp *= 0.6;
  }
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(acc, mean, sd);
  acc = (acc - mean[0]) * (s.contrast / std::max(sd[0], 1e-9)) + s.mean;
  return acc;
}

cv::Mat checker(const TextureSpec& s, int n) {
  cv::Mat m(n, n, CV_32F);
  const int half = n / 2;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const bool dark = ((x < half) != (y < half));
      m.at<float>(y, x) = static_cast<float>(dark ? s.mean - s.contrast : s.mean + s.contrast);
    }
  }
  return m;
}

cv::Mat bricks(const TextureSpec& s, int n) {
  // Four courses of two bricks per tile, mortar one sixteenth of a course, with per-brick
  // brightness drawn from the seed.
  cv::RNG rng(s.seed);
  cv::Mat m(n, n, CV_32F, cv::Scalar(s.mean - s.contrast));
  const int course = n / 4;
  const int mortar = std::max(1, course / 16);
  for (int row = 0; row < 4; ++row) {
    const int shift = (row % 2) * (n / 4);
    for (int b = -1; b < 2; ++b) {
      const int x0 = b * (n / 2) + shift + mortar;
      const int x1 = x0 + n / 2 - 2 * mortar;
      const float level = static_cast<float>(s.mean + s.contrast * rng.uniform(0.2, 1.0));
      for (int y = row * course + mortar; y < (row + 1) * course - mortar; ++y) {
        for (int x = x0; x < x1; ++x)
          m.at<float>(y, (x % n + n) % n) = level;
      }
    }
  }
  return m;
}

}  // namespace

Texture Texture::make(const TextureSpec& spec, const std::string& what) {
  Texture t;
  cv::Mat base;
  switch (spec.kind) {
    case TextureSpec::Kind::uniform:
      base = cv::Mat(4, 4, CV_32F, cv::Scalar(spec.mean));
      t.texels_per_m_ = 4.0 / spec.tile_m;
      break;
    case TextureSpec::Kind::noise:
      base = value_noise(spec, texels(spec.tile_m, spec.texels_per_m));
      t.texels_per_m_ = base.cols / spec.tile_m;
      break;
    case TextureSpec::Kind::checker:
      base = checker(spec, texels(spec.tile_m, spec.texels_per_m));
      t.texels_per_m_ = base.cols / spec.tile_m;
      break;
    case TextureSpec::Kind::bricks:
      base = bricks(spec, texels(spec.tile_m, spec.texels_per_m));
      t.texels_per_m_ = base.cols / spec.tile_m;
      break;
    case TextureSpec::Kind::image: {
      // The non-throwing overloads: a path the file system refuses (too long, say) is a bad
      // scene file, not a crash (found by fuzz_world_scene). Only regular files are read, so a
      // device or a FIFO named in a scene cannot block the loader.
      std::error_code ec;
      const bool exists = std::filesystem::exists(spec.path, ec);
      if (ec || !exists) {
        throw WorldError(what + ": image '" + spec.path +
                         "' does not exist (install the Debian package that ships it, "
                         "e.g. mrpt-common or opencv-doc: scripts/setup)");
      }
      if (!std::filesystem::is_regular_file(spec.path, ec) || ec)
        throw WorldError(what + ": image '" + spec.path + "' is not a regular file");
      cv::Mat img;
      try {
        img = cv::imread(spec.path, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception&) {
        img.release();
      }
      if (img.empty()) throw WorldError(what + ": cannot read '" + spec.path + "' as an image");
      // Texture t runs along the surface's v edge, usually upwards: row 0 at the bottom.
      cv::flip(img, img, 0);
      img.convertTo(base, CV_32F);
      t.texels_per_m_ = base.cols / spec.tile_m;
      break;
    }
  }
  cv::threshold(base, base, 255.0, 255.0, cv::THRESH_TRUNC);
  cv::threshold(base, base, 0.0, 0.0, cv::THRESH_TOZERO);
  t.levels_.push_back(base);
  t.per_m_f_ = static_cast<float>(t.texels_per_m_);
  while (t.levels_.back().cols >= 8 && t.levels_.back().rows >= 8) {
    cv::Mat down;
    cv::pyrDown(t.levels_.back(), down);
    t.levels_.push_back(down);
  }
  float scale = 1.0f;
  for (const cv::Mat& img : t.levels_) {
    Level l;
    l.data = img.data;
    l.step = img.step[0];
    l.cols = img.cols;
    l.rows = img.rows;
    l.inv_cols = 1.0 / img.cols;
    l.inv_rows = 1.0 / img.rows;
    l.per_m = t.per_m_f_ / scale;
    t.unpacked_.push_back(l);
    scale *= 2.0f;
  }
  return t;
}

namespace {

// i mod n in [0, n) (n > 0) for any i, as `i % n`, plus n when negative, gives it; by the
// reciprocal and a correction rather than an integer division, which is slow and not
// pipelined (two per sample).
int wrap_index(int i, int n, double inv_n) {
  int r = i - static_cast<int>(i * inv_n) * n;
  while (r < 0)
    r += n;
  while (r >= n)
    r -= n;
  return r;
}

// std::floor of a float of magnitude below 2^31, as an int: without SSE4.1 the library floor
// is a long sequence, and the cast after it is needed anyway.
int floor_int(float x) {
  const int i = static_cast<int>(x);
  return static_cast<float>(i) > x ? i - 1 : i;
}

}  // namespace

float Texture::sample(float s_m, float t_m, float texels_per_pixel) const {
  int lv = 0;
  float scale = 1.0f;
  const int last = levels() - 1;
  while (texels_per_pixel > 2.0f * scale && lv < last) {
    scale *= 2.0f;
    ++lv;
  }
  const Level& img = unpacked_[static_cast<std::size_t>(lv)];
  const float per_m = img.per_m;  // per_m_f_ / scale, exactly (scale is a power of two)
  const float x = s_m * per_m - 0.5f;
  const float y = t_m * per_m - 0.5f;
  const int ix = floor_int(x);
  const int iy = floor_int(y);
  const float ax = x - static_cast<float>(ix);
  const float ay = y - static_cast<float>(iy);
  const int w = img.cols;
  const int h = img.rows;
  const int x0 = wrap_index(ix, w, img.inv_cols);
  const int y0 = wrap_index(iy, h, img.inv_rows);
  const int x1 = x0 + 1 == w ? 0 : x0 + 1;
  const int y1 = y0 + 1 == h ? 0 : y0 + 1;
  const auto* r0 =
      reinterpret_cast<const float*>(img.data + img.step * static_cast<std::size_t>(y0));
  const auto* r1 =
      reinterpret_cast<const float*>(img.data + img.step * static_cast<std::size_t>(y1));
  const float top = r0[x0] + ax * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + ax * (r1[x1] - r1[x0]);
  return top + ay * (bottom - top);
}

}  // namespace vergence::world
