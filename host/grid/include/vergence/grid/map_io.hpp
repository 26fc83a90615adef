// ROS map_server / map_saver files: a YAML description plus a PGM image
// (http://wiki.ros.org/map_server). Loading follows map_server exactly: p = (255 - x) / 255
// (x / 255 with `negate: 1`), and in `trinary` mode p > occupied_thresh is occupied (100),
// p < free_thresh is free (0), anything else unknown (-1); `scale` keeps the values in between
// as 99 (p - free) / (occupied - free); `raw` takes the pixel value as the cell value. The first
// image row is the top of the map (the largest Y). Saving follows map_saver: P5 PGM, occupied 0,
// free 254, unknown 205, thresholds 65 / 25 on the 0..100 value.
#pragma once

#include "vergence/grid/occupancy_grid.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vergence::grid {

// Every problem with a map file: the message names the file, the key and what was expected.
class MapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MapMode { trinary, scale, raw };

struct MapMetadata {
  std::string image;  // as written in the YAML (relative to the YAML's folder unless absolute)
  double resolution_m = 0.05;
  Pose2 origin{};
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool negate = false;
  MapMode mode = MapMode::trinary;
};

// A grey image, row 0 at the top.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, width * height
};

// Limits that keep a hostile or oversized file from exhausting memory (docs/grid.md): a side
// of at most 20000 cells, and at most 2^24 cells in all (4096 x 4096; 205 m square at 5 cm).
// Reading and merging cost some 30 bytes a cell, so the largest map takes about 0.5 GB;
// a 20000 x 20000 map took 11 GB and a minute, and is refused with a hint to downsample.
inline constexpr int kMaxMapDimension = 20000;
inline constexpr std::uint64_t kMaxMapCells = std::uint64_t{1} << 24U;
// The image file: 16-bit ASCII PGM needs up to 6 bytes a cell; PNG far less.
inline constexpr std::uintmax_t kMaxMapImageBytes = 8 * kMaxMapCells;

// Throws MapFileError naming `source` when width x height is more than kMaxMapCells.
void check_map_cells(int width, int height, const std::string& source);

// Parses the YAML text; `source` names the file in errors.
MapMetadata parse_map_yaml(std::string_view yaml_text, const std::string& source);
// Decodes a binary (P5) or ASCII (P2) PGM, 8 or 16 bit (16-bit samples scaled to 8).
GrayImage decode_pgm(std::span<const std::uint8_t> bytes, const std::string& source);
// map_server's conversion of an image to cell values in -1..100 (nav_msgs/OccupancyGrid order:
// row 0 is the bottom of the map).
std::vector<std::int8_t> image_to_cells(const GrayImage& image, const MapMetadata& meta);
// Cell values (-1..100) into a grid: -1 unknown, otherwise p = value / 100, clamped.
OccupancyGrid grid_from_cells(const std::vector<std::int8_t>& cells, int width, int height,
                              double resolution_m, const Pose2& origin);
// A grid as nav_msgs/OccupancyGrid values: -1 unknown, otherwise round(100 p).
std::vector<std::int8_t> cells_from_grid(const OccupancyGrid& grid);

// Loads `yaml_path` and the image it names (PGM natively; PNG and others through OpenCV).
OccupancyGrid load_map(const std::filesystem::path& yaml_path);

struct SaveOptions {
  int occupied_threshold = 65;      // cell value >= this is written occupied (0)
  int free_threshold = 25;          // cell value <= this is written free (254)
  MapMode mode = MapMode::trinary;  // kScale writes 255 - round(2.55 value) for known cells
};
// Writes <yaml_path> and <yaml_path stem>.pgm beside it, as map_saver does.
void save_map(const OccupancyGrid& grid, const std::filesystem::path& yaml_path,
              const SaveOptions& options = {});
// The same from cell values (-1..100, nav_msgs/OccupancyGrid order), as map_saver writes a
// received map: save_map(grid) is save_cells(cells_from_grid(grid), ...).
void save_cells(const std::vector<std::int8_t>& cells, int width, int height, double resolution_m,
                const Pose2& origin, const std::filesystem::path& yaml_path,
                const SaveOptions& options = {});

}  // namespace vergence::grid
