// Textures of scene surfaces: 8-bit grayscale tiles repeated over a surface, with a mip pyramid
// so that distant surfaces are not aliased. Procedural kinds (value noise, checkerboard,
// bricks, uniform) are generated from a seed; image textures are photographs loaded at run time
// from Debian packages (mrpt-common, opencv-doc), never copied into the tree.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vergence::world {

struct TextureSpec {
  enum class Kind { uniform, noise, checker, bricks, image };
  Kind kind = Kind::noise;
  double tile_m = 1.0;          // physical size of one tile (image: its width)
  double texels_per_m = 256.0;  // procedural resolution
  std::uint32_t seed = 1;
  double mean = 128.0;      // grey level
  double contrast = 60.0;   // noise SD, or half the checker/brick amplitude
  double feature_m = 0.05;  // noise: coarsest blob size
  std::string path;         // image only
};

class Texture {
 public:
  // Throws WorldError when an image cannot be read (naming the file and the package).
  static Texture make(const TextureSpec& spec, const std::string& what);

  // Bilinear sample at texel coordinates of level 0 (wrapping), from the pyramid level whose
  // texels best match `texels_per_pixel` of level 0.
  float sample(float s_m, float t_m, float texels_per_pixel) const;

  double texels_per_m() const { return texels_per_m_; }
  const cv::Mat& level(int i) const { return levels_[static_cast<std::size_t>(i)]; }
  int levels() const { return static_cast<int>(levels_.size()); }

 private:
  // What sample() reads of one level, unpacked from its cv::Mat (whose buffer it points into,
  // shared by every copy of the Texture): sample() runs for every pixel drawn.
  struct Level {
    const std::uint8_t* data = nullptr;
    std::size_t step = 0;  // bytes per row
    int cols = 0;
    int rows = 0;
    double inv_cols = 0.0;
    double inv_rows = 0.0;
    float per_m = 0.0f;  // texels per metre of this level
  };
  std::vector<cv::Mat> levels_;  // CV_32F, level 0 full resolution
  std::vector<Level> unpacked_;  // one per level
  double texels_per_m_ = 1.0;
  float per_m_f_ = 1.0f;
};

}  // namespace vergence::world
