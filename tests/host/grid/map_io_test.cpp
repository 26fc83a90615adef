#include "vergence/grid/map_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

namespace vergence::grid {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(VERGENCE_BINARY_DIR) / "tmp" / ("grid_map_io_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::string message_of_pgm(const fs::path& pgm) {
  std::ifstream in(pgm, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  try {
    (void)decode_pgm(bytes, pgm.string());
  } catch (const MapFileError& e) {
    return e.what();
  }
  return "";
}

std::string message_of(const fs::path& yaml) {
  try {
    (void)load_map(yaml);
  } catch (const MapFileError& e) {
    return e.what();
  }
  return "";
}

TEST(MapIo, RoundTripKeepsGeometryAndTrinaryValues) {
  OccupancyGrid g(37, 23, 0.05, {-1.25, 3.5, 0.3});
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> kind(0, 2);
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const int k = kind(rng);
      if (k == 1) g.set_probability(ix, iy, 0.02);
      if (k == 2) g.set_probability(ix, iy, 0.98);
    }
  }
  const fs::path dir = temp_dir("roundtrip");
  save_map(g, dir / "map.yaml");
  ASSERT_TRUE(fs::exists(dir / "map.pgm"));
  const OccupancyGrid r = load_map(dir / "map.yaml");
  EXPECT_EQ(r.width(), g.width());
  EXPECT_EQ(r.height(), g.height());
  EXPECT_DOUBLE_EQ(r.resolution_m(), 0.05);
  EXPECT_NEAR(r.origin().x, -1.25, 1e-6);
  EXPECT_NEAR(r.origin().y, 3.5, 1e-6);
  EXPECT_NEAR(r.origin().theta, 0.3, 1e-6);
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      ASSERT_EQ(r.is_known(ix, iy), g.is_known(ix, iy)) << ix << "," << iy;
      if (g.is_known(ix, iy)) {
        EXPECT_EQ(r.probability(ix, iy) > 0.5, g.probability(ix, iy) > 0.5) << ix << "," << iy;
      }
    }
  }
}

TEST(MapIo, SavesAsMapSaverDoes) {
  OccupancyGrid g(3, 2, 0.1);
  g.set_probability(0, 0, 0.0);  // free -> 254
  g.set_probability(1, 0, 1.0);  // occupied -> 0, unknown (2, 0) -> 205
  g.set_probability(0, 1, 0.5);  // 50: neither -> 205
  const fs::path dir = temp_dir("saver");
  save_map(g, dir / "m.yaml");
  std::ifstream in(dir / "m.pgm", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 6U);
  EXPECT_EQ(bytes.substr(0, 3), "P5\n");
  // The last 6 bytes: the top row (iy = 1) first, then the bottom row (map_saver flips rows).
  const std::string px = bytes.substr(bytes.size() - 6);
  EXPECT_EQ(static_cast<unsigned char>(px[0]), 205);
  EXPECT_EQ(static_cast<unsigned char>(px[3]), 254);
  EXPECT_EQ(static_cast<unsigned char>(px[4]), 0);
  EXPECT_EQ(static_cast<unsigned char>(px[5]), 205);
}

TEST(MapIo, CellsAreSavedAsTheGridTheyCameFromAndAWrongCountIsRefused) {
  OccupancyGrid g(3, 2, 0.1, {1.0, -2.0, 0.0});
  g.set_probability(0, 0, 0.0);
  g.set_probability(1, 0, 1.0);
  g.set_probability(0, 1, 0.5);
  const fs::path dir = temp_dir("cells");
  save_map(g, dir / "grid.yaml");
  save_cells(cells_from_grid(g), 3, 2, 0.1, g.origin(), dir / "cells.yaml");
  const auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(dir / "grid.pgm"), bytes(dir / "cells.pgm"));
  std::string yaml = bytes(dir / "cells.yaml");
  EXPECT_EQ(bytes(dir / "grid.yaml").substr(bytes(dir / "grid.yaml").find('\n')),
            yaml.substr(yaml.find('\n')))
      << "the same but the image's name";
  try {
    save_cells(std::vector<std::int8_t>(5, 0), 3, 2, 0.1, {}, dir / "short.yaml");
    FAIL() << "expected an error";
  } catch (const MapFileError& e) {
    EXPECT_NE(std::string{e.what()}.find("short.yaml: 5 cells for a map of 3 x 2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "short.pgm"));
}

TEST(MapIo, LoadsLikeMapServerIncludingNegateAndScale) {
  const fs::path dir = temp_dir("server");
  // 4 x 1 image: 0 (black), 254 (white), 205 (unknown grey), 128 (mid grey).
  write(dir / "m.pgm", std::string("P5 4 1 255\n") + std::string("\x00\xfe\xcd\x80", 4));
  write(dir / "m.yaml",
        "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid t = load_map(dir / "m.yaml");
  EXPECT_GT(t.probability(0, 0), 0.9);
  EXPECT_LT(t.probability(1, 0), 0.1);
  EXPECT_FALSE(t.is_known(2, 0));
  EXPECT_FALSE(t.is_known(3, 0));  // p = 0.498: between the thresholds, trinary -> unknown
  write(dir / "n.yaml",
        "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid n = load_map(dir / "n.yaml");
  EXPECT_LT(n.probability(0, 0), 0.1);
  EXPECT_GT(n.probability(1, 0), 0.9);
  write(dir / "s.yaml",
        "image: m.pgm\nmode: scale\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid s = load_map(dir / "s.yaml");
  ASSERT_TRUE(s.is_known(3, 0));
  // 99 (p - free) / (occ - free), p = 127/255.
  EXPECT_NEAR(s.probability(3, 0),
              static_cast<int>(99.0 * (127.0 / 255.0 - 0.196) / (0.65 - 0.196)) / 100.0, 1e-3);
}

TEST(MapIo, TopImageRowIsTheTopOfTheMap) {
  const fs::path dir = temp_dir("flip");
  write(dir / "m.pgm", "P2\n1 2\n255\n0\n254\n");
  write(dir / "m.yaml",
        "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid g = load_map(dir / "m.yaml");
  EXPECT_GT(g.probability(0, 1), 0.9);  // first row (black) at the top
  EXPECT_LT(g.probability(0, 0), 0.1);
}

TEST(MapIo, BadFilesGiveClearErrors) {
  const fs::path dir = temp_dir("bad");
  const std::string ok_tail =
      "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  write(dir / "good.pgm", "P5 2 2 255\n" + std::string(4, '\xfe'));
  EXPECT_NE(message_of(dir / "absent.yaml").find("cannot open"), std::string::npos);

  write(dir / "noimage.yaml", ok_tail);
  EXPECT_NE(message_of(dir / "noimage.yaml").find("'image'"), std::string::npos);

  write(dir / "nores.yaml",
        "image: good.pgm\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(message_of(dir / "nores.yaml").find("missing key 'resolution'"), std::string::npos);

  write(dir / "negres.yaml",
        "image: good.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(message_of(dir / "negres.yaml").find("resolution"), std::string::npos);

  write(dir / "origin.yaml",
        "image: good.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(message_of(dir / "origin.yaml").find("[x, y, yaw]"), std::string::npos);

  write(dir / "mode.yaml", "image: good.pgm\nmode: fancy\n" + ok_tail);
  EXPECT_NE(message_of(dir / "mode.yaml").find("trinary, scale or raw"), std::string::npos);

  write(dir / "thresh.yaml",
        "image: good.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.1\nfree_thresh: 0.5\n");
  EXPECT_NE(message_of(dir / "thresh.yaml").find("free_thresh"), std::string::npos);

  write(dir / "yaml.yaml", "image: [unclosed\n");
  EXPECT_NE(message_of(dir / "yaml.yaml").find("not valid YAML"), std::string::npos);

  write(dir / "missing.yaml", "image: nowhere.pgm\n" + ok_tail);
  EXPECT_NE(message_of(dir / "missing.yaml").find("nowhere.pgm"), std::string::npos);

  write(dir / "trunc.pgm", "P5 4 4 255\n" + std::string(5, '\x00'));
  write(dir / "trunc.yaml", "image: trunc.pgm\n" + ok_tail);
  EXPECT_NE(message_of(dir / "trunc.yaml").find("truncated"), std::string::npos);

  write(dir / "huge.pgm", "P5 100000 100000 255\n");
  write(dir / "huge.yaml", "image: huge.pgm\n" + ok_tail);
  EXPECT_NE(message_of(dir / "huge.yaml").find("outside"), std::string::npos);

  write(dir / "junk.pgm", "hello");
  write(dir / "junk.yaml", "image: junk.pgm\n" + ok_tail);
  EXPECT_NE(message_of(dir / "junk.yaml").find("junk.pgm"), std::string::npos);
}

TEST(MapIo, UnknownKeysAndBadNegateAreRefusedNamingKeyAndFile) {
  const fs::path dir = temp_dir("keys");
  write(dir / "good.pgm", "P5 2 2 255\n" + std::string(4, '\xfe'));
  const std::string base =
      "image: good.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  write(dir / "typo.yaml", base + "negate: 0\nsmallhdr: 1\n");
  const std::string typo = message_of(dir / "typo.yaml");
  EXPECT_NE(typo.find("typo.yaml:7:"), std::string::npos) << "file and line: " << typo;
  EXPECT_NE(typo.find("unknown key"), std::string::npos) << typo;
  EXPECT_NE(typo.find("(smallhdr)"), std::string::npos) << typo;
  write(dir / "negate.yaml", base + "negate: 2\n");
  const std::string negate = message_of(dir / "negate.yaml");
  EXPECT_NE(negate.find("negate.yaml:6:"), std::string::npos) << negate;
  EXPECT_NE(negate.find("expected 0, 1, false or true, got '2' (negate)"), std::string::npos)
      << negate;
  for (const char* ok : {"negate: 1\n", "negate: true\n", "negate: false\n"}) {
    write(dir / "ok.yaml", base + ok);
    EXPECT_EQ(message_of(dir / "ok.yaml"), "") << ok;
  }
}

TEST(MapIo, ImagesThatAreFoldersEmptyOrTooLargeAreNamed) {
  const fs::path dir = temp_dir("images");
  const std::string tail =
      "resolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  fs::create_directories(dir / "folder.pgm");
  write(dir / "folder.yaml", "image: folder.pgm\n" + tail);
  const std::string folder = message_of(dir / "folder.yaml");
  EXPECT_NE(folder.find("folder.yaml"), std::string::npos) << folder;
  EXPECT_NE(folder.find((dir / "folder.pgm").string() + "' is a folder"), std::string::npos)
      << folder;
  write(dir / "empty.pgm", "");
  write(dir / "empty.yaml", "image: empty.pgm\n" + tail);
  const std::string empty = message_of(dir / "empty.yaml");
  EXPECT_NE(empty.find((dir / "empty.pgm").string() + "' is empty"), std::string::npos) << empty;
  // A PNG that OpenCV cannot decode: named, not a raw library error.
  write(dir / "broken.png", "\x89PNG\r\n\x1a\n not really");
  write(dir / "broken.yaml", "image: broken.png\n" + tail);
  const std::string broken = message_of(dir / "broken.yaml");
  EXPECT_NE(broken.find("broken.png"), std::string::npos) << broken;
  // The YAML itself must be a regular file: /dev/zero is not read until memory runs out.
  const std::string zero = message_of("/dev/zero");
  EXPECT_NE(zero.find("/dev/zero: the map YAML file is a character device"), std::string::npos)
      << zero;
  // More cells than kMaxMapCells: refused before the pixels are decoded.
  write(dir / "cells.pgm", "P5 4097 4097 255\n" + std::string(4097U * 4097U, '\xfe'));
  const std::string cells = message_of_pgm(dir / "cells.pgm");
  EXPECT_NE(cells.find("cells.pgm"), std::string::npos) << cells;
  EXPECT_NE(cells.find("4097 x 4097 = 16785409 cells; at most 16777216"), std::string::npos)
      << cells;
}

TEST(MapIo, CellsOfGridFollowNavMsgs) {
  OccupancyGrid g(2, 1, 0.1);
  g.set_probability(1, 0, 0.8);
  const auto cells = cells_from_grid(g);
  ASSERT_EQ(cells.size(), 2U);
  EXPECT_EQ(cells[0], -1);
  EXPECT_EQ(cells[1], 80);
}

}  // namespace
}  // namespace vergence::grid
