#include "vergence/grid/map_io.hpp"

#include "vergence/common/read_file.hpp"

#include <yaml-cpp/yaml.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

#include "vergence/common/yaml_reader.hpp"

namespace vergence::grid {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw MapFileError(source + ": " + what);
}

void throw_map_error(const common::yaml::Problem& p) {
  throw MapFileError(p.message());
}

// A key the map_server format requires.
YAML::Node required(const common::yaml::Reader& r, const YAML::Node& doc, const char* key,
                    const std::string& shape) {
  const YAML::Node n = doc[key];
  if (!n) r.fail(doc, key, "missing key '" + std::string{key} + "'; expected " + shape);
  return n;
}

}  // namespace

void check_map_cells(int width, int height, const std::string& source) {
  const auto cells = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (cells > kMaxMapCells) {
    fail(source, "the map has " + std::to_string(width) + " x " + std::to_string(height) + " = " +
                     std::to_string(cells) + " cells; at most " + std::to_string(kMaxMapCells) +
                     " (4096 x 4096) are read: downsample it (e.g. a coarser resolution) or crop "
                     "it to the area to merge");
  }
}

MapMetadata parse_map_yaml(std::string_view yaml_text, const std::string& source) {
  using common::yaml::Range;
  const common::yaml::Reader r{source, throw_map_error};
  const YAML::Node doc = r.load(std::string(yaml_text), common::kMaxYamlFileBytes, 4,
                                "a map_server map (image, resolution, origin, ...)");
  r.expect_map(doc, "", "a YAML mapping with keys image, resolution, origin, ...");
  // map_server's keys and no others: a misspelt key would otherwise be dropped silently and its
  // default taken instead.
  r.expect_keys(
      doc, "",
      {"image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate", "mode"});
  MapMetadata meta;
  meta.image = r.text(required(r, doc, "image", "the PGM file name"), "image");
  meta.resolution_m =
      r.number(required(r, doc, "resolution", "metres per cell"), "resolution", Range::above(0.0));
  const YAML::Node origin = required(r, doc, "origin", "a list [x, y, yaw]");
  if (!origin.IsSequence() || origin.size() != 3)
    r.fail(origin, "origin", "expected a list [x, y, yaw], got " + r.shown(origin));
  meta.origin = {r.number(origin[0], "origin[0]", Range::any()),
                 r.number(origin[1], "origin[1]", Range::any()),
                 r.number(origin[2], "origin[2]", Range::any())};
  meta.occupied_thresh = r.number(required(r, doc, "occupied_thresh", "a number in [0, 1]"),
                                  "occupied_thresh", Range::between(0.0, 1.0));
  meta.free_thresh = r.number(required(r, doc, "free_thresh", "a number in [0, 1]"), "free_thresh",
                              Range::between(0.0, 1.0));
  if (meta.free_thresh > meta.occupied_thresh)
    r.fail(doc["free_thresh"], "free_thresh", "expected 0 <= free_thresh <= occupied_thresh <= 1");
  meta.negate = r.choice<bool>(required(r, doc, "negate", "0 or 1"), "negate",
                               {{"0", false}, {"1", true}, {"false", false}, {"true", true}});
  if (const YAML::Node mode = doc["mode"])
    meta.mode = r.choice<MapMode>(
        mode, "mode",
        {{"trinary", MapMode::trinary}, {"scale", MapMode::scale}, {"raw", MapMode::raw}});
  return meta;
}

GrayImage decode_pgm(std::span<const std::uint8_t> bytes, const std::string& source) {
  std::size_t pos = 0;
  auto skip_space_and_comments = [&] {
    while (pos < bytes.size()) {
      if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n')
          ++pos;
      } else if (std::isspace(bytes[pos]) != 0) {
        ++pos;
      } else {
        break;
      }
    }
  };
  auto read_uint = [&](const char* what) {
    skip_space_and_comments();
    if (pos >= bytes.size() || std::isdigit(bytes[pos]) == 0) {
      fail(source, std::string("PGM header: expected the ") + what);
    }
    long v = 0;
    while (pos < bytes.size() && std::isdigit(bytes[pos]) != 0) {
      v = v * 10 + (bytes[pos] - '0');
      if (v > 1000000) fail(source, std::string("PGM header: ") + what + " is too large");
      ++pos;
    }
    return static_cast<int>(v);
  };
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    fail(source, "not a PGM image (expected the magic 'P5' or 'P2')");
  }
  const bool ascii = bytes[1] == '2';
  pos = 2;
  GrayImage img;
  img.width = read_uint("width");
  img.height = read_uint("height");
  const int maxval = read_uint("maximum value");
  if (img.width <= 0 || img.height <= 0 || img.width > kMaxMapDimension ||
      img.height > kMaxMapDimension) {
    fail(source, "PGM size " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                     " is outside 1.." + std::to_string(kMaxMapDimension));
  }
  check_map_cells(img.width, img.height, source);
  if (maxval <= 0 || maxval > 65535) fail(source, "PGM maximum value must be in 1..65535");
  const std::size_t n = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
  const std::size_t sample_bytes = maxval > 255 ? 2 : 1;
  if (!ascii) {
    // Exactly one whitespace byte separates the header from the samples.
    if (pos >= bytes.size() || std::isspace(bytes[pos]) == 0) {
      fail(source, "PGM header must end with one whitespace byte");
    }
    ++pos;
    if (bytes.size() - pos < n * sample_bytes) {
      fail(source, "PGM data is truncated: expected " + std::to_string(n * sample_bytes) +
                       " bytes of pixels, found " + std::to_string(bytes.size() - pos));
    }
  } else if (bytes.size() - pos < 2 * n - 1) {
    // Each ASCII sample needs at least a digit and a separator.
    fail(source, "PGM data is truncated: expected " + std::to_string(n) + " ASCII samples");
  }
  img.pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int v = 0;
    if (ascii) {
      v = read_uint("pixel value");
    } else if (sample_bytes == 2) {
      v = (bytes[pos] << 8) | bytes[pos + 1];
      pos += 2;
    } else {
      v = bytes[pos++];
    }
    if (v > maxval) fail(source, "PGM pixel value exceeds the maximum value");
    img.pixels[i] = static_cast<std::uint8_t>(std::lround(255.0 * v / maxval));
  }
  return img;
}

std::vector<std::int8_t> image_to_cells(const GrayImage& image, const MapMetadata& meta) {
  std::vector<std::int8_t> cells(image.pixels.size());
  for (int r = 0; r < image.height; ++r) {
    // map_server: the image's first row is the map's last (top) row.
    const int iy = image.height - 1 - r;
    for (int ix = 0; ix < image.width; ++ix) {
      const std::size_t src = static_cast<std::size_t>(r) * static_cast<std::size_t>(image.width) +
                              static_cast<std::size_t>(ix);
      const std::size_t dst = static_cast<std::size_t>(iy) * static_cast<std::size_t>(image.width) +
                              static_cast<std::size_t>(ix);
      const int x = image.pixels[src];
      if (meta.mode == MapMode::raw) {
        cells[dst] = static_cast<std::int8_t>(x > 100 ? -1 : x);
        continue;
      }
      const double p = meta.negate ? x / 255.0 : (255.0 - x) / 255.0;
      std::int8_t v = -1;
      if (p > meta.occupied_thresh) {
        v = 100;
      } else if (p < meta.free_thresh) {
        v = 0;
      } else if (meta.mode == MapMode::scale && meta.occupied_thresh > meta.free_thresh) {
        const double ratio = (p - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
        v = static_cast<std::int8_t>(99.0 * ratio);
      }
      cells[dst] = v;
    }
  }
  return cells;
}

OccupancyGrid grid_from_cells(const std::vector<std::int8_t>& cells, int width, int height,
                              double resolution_m, const Pose2& origin) {
  OccupancyGrid grid(width, height, resolution_m, origin);
  for (int iy = 0; iy < height; ++iy) {
    for (int ix = 0; ix < width; ++ix) {
      const int v = cells[grid.index(ix, iy)];
      if (v >= 0) grid.set_probability(ix, iy, std::min(v, 100) / 100.0);
    }
  }
  return grid;
}

std::vector<std::int8_t> cells_from_grid(const OccupancyGrid& grid) {
  std::vector<std::int8_t> cells(grid.log_odds_data().size(), -1);
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      if (!grid.is_known(ix, iy)) continue;
      cells[grid.index(ix, iy)] =
          static_cast<std::int8_t>(std::lround(100.0 * grid.probability(ix, iy)));
    }
  }
  return cells;
}

OccupancyGrid load_map(const std::filesystem::path& yaml_path) {
  const std::string src = yaml_path.string();
  const common::FileText yaml = common::read_file_bounded(yaml_path, common::kMaxYamlFileBytes);
  if (!yaml.ok) fail(src, "the map YAML file " + yaml.error);
  const MapMetadata meta = parse_map_yaml(yaml.text, src);
  std::filesystem::path image_path(meta.image);
  if (image_path.is_relative()) image_path = yaml_path.parent_path() / image_path;
  const std::string isrc = image_path.string();
  const common::FileText image = common::read_file_bounded(image_path, kMaxMapImageBytes);
  if (!image.ok) fail(src, "key 'image': '" + isrc + "' " + image.error);
  if (image.text.empty()) {
    fail(src, "key 'image': '" + isrc + "' is empty; expected a PGM or PNG image");
  }
  const std::span<const std::uint8_t> bytes{
      reinterpret_cast<const std::uint8_t*>(image.text.data()), image.text.size()};
  GrayImage img;
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    img = decode_pgm(bytes, isrc);
  } else {
    // Other formats (PNG, BMP, ...) through OpenCV, averaged to grey as map_server does.
    cv::Mat m;
    try {
      const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U,
                        const_cast<std::uint8_t*>(bytes.data()));
      m = cv::imdecode(raw, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      fail(isrc, "not an image that can be read (expected a PGM or PNG): " + e.msg);
    }
    if (m.empty()) fail(isrc, "not an image that can be read (expected a PGM or PNG)");
    if (m.cols > kMaxMapDimension || m.rows > kMaxMapDimension) fail(isrc, "image too large");
    check_map_cells(m.cols, m.rows, isrc);
    img.width = m.cols;
    img.height = m.rows;
    img.pixels.assign(m.datastart, m.dataend);
  }
  const auto cells = image_to_cells(img, meta);
  return grid_from_cells(cells, img.width, img.height, meta.resolution_m, meta.origin);
}

void save_map(const OccupancyGrid& grid, const std::filesystem::path& yaml_path,
              const SaveOptions& options) {
  save_cells(cells_from_grid(grid), grid.width(), grid.height(), grid.resolution_m(), grid.origin(),
             yaml_path, options);
}

void save_cells(const std::vector<std::int8_t>& cells, int width, int height, double resolution_m,
                const Pose2& origin, const std::filesystem::path& yaml_path,
                const SaveOptions& options) {
  if (width <= 0 || height <= 0 ||
      cells.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw MapFileError(yaml_path.string() + ": " + std::to_string(cells.size()) +
                       " cells for a map of " + std::to_string(width) + " x " +
                       std::to_string(height));
  }
  std::filesystem::path pgm_path = yaml_path;
  pgm_path.replace_extension(".pgm");
  std::ofstream pgm(pgm_path, std::ios::binary);
  if (!pgm) throw MapFileError(pgm_path.string() + ": cannot open for writing");
  pgm << "P5\n# CREATOR: vergence map_io " << resolution_m << " m/pix\n"
      << width << ' ' << height << "\n255\n";
  std::vector<char> row(static_cast<std::size_t>(width));
  for (int iy = height - 1; iy >= 0; --iy) {
    for (int ix = 0; ix < width; ++ix) {
      const int v = cells[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width) +
                          static_cast<std::size_t>(ix)];
      int pixel = 205;
      if (v >= 0 && options.mode == MapMode::scale) {
        pixel = 255 - static_cast<int>(std::lround(2.55 * v));
      } else if (v >= 0 && v <= options.free_threshold) {
        pixel = 254;
      } else if (v >= options.occupied_threshold) {
        pixel = 0;
      }
      row[static_cast<std::size_t>(ix)] = static_cast<char>(static_cast<unsigned char>(pixel));
    }
    pgm.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
  if (!pgm) throw MapFileError(pgm_path.string() + ": write failed");
  std::ofstream yaml(yaml_path);
  if (!yaml) throw MapFileError(yaml_path.string() + ": cannot open for writing");
  char buf[256];
  std::snprintf(buf, sizeof buf, "origin: [%.6f, %.6f, %.6f]\n", origin.x, origin.y, origin.theta);
  yaml << "image: " << pgm_path.filename().string() << "\n"
       << (options.mode == MapMode::scale ? "mode: scale\n" : "")
       << "resolution: " << std::to_string(resolution_m) << "\n"
       << buf << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!yaml) throw MapFileError(yaml_path.string() + ": write failed");
}

}  // namespace vergence::grid
