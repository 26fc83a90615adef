// Fuzz target: the map_server loader's parsers (host/grid map_io) — the YAML description and the
// PGM image, then map_server's conversion of the image into cells and a grid. Any input must
// give a grid or a MapFileError, never a crash or a sanitizer report.
#include "vergence/grid/map_io.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vergence::grid;
  const std::span<const std::uint8_t> bytes(data, size);
  MapMetadata meta;
  try {
    meta = parse_map_yaml(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const MapFileError&) {
    meta = MapMetadata{};
  }
  try {
    const GrayImage img = decode_pgm(bytes, "fuzz.pgm");
    if (static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) <= (1U << 22)) {
      for (MapMode mode : {MapMode::trinary, MapMode::scale, MapMode::raw}) {
        meta.mode = mode;
        const auto cells = image_to_cells(img, meta);
        const OccupancyGrid g =
            grid_from_cells(cells, img.width, img.height, meta.resolution_m, meta.origin);
        (void)cells_from_grid(g);
      }
    }
  } catch (const MapFileError&) {
  }
  return 0;
}
