// vergence-image-tool: stamps and checks head-controller images (headlink/image.hpp). Built
// with the host compiler as part of the firmware build.
//
//   vergence-image-tool stamp IN.bin OUT.bin HEADER.bin MAJOR.MINOR.PATCH NAME
//       IN.bin is the application slot's content from objcopy (header area first). Writes the
//       stamped image and, separately, its 512-byte header area (for objcopy --update-section).
//   vergence-image-tool check IMAGE.bin
//       Prints the header and exits non-zero with the reason if the image is not valid.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "headlink/image.hpp"

namespace {

namespace image = headlink::image;

// The application slot of the STM32F405 head controller, from headlink's table of boards
// (firmware/board/stm32f405's flash_layout.hpp asserts the same numbers; the host tool does not
// include board headers).
constexpr image::Slot kSlot = image::kHeadControllerTarget.slot;

bool read_file(const char* path, std::vector<std::uint8_t>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  out.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  return true;
}

bool write_file(const char* path, std::span<const std::uint8_t> bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(f);
}

bool parse_version(std::string_view s, image::Version& v) {
  unsigned a = 0, b = 0, c = 0;
  if (std::sscanf(std::string(s).c_str(), "%u.%u.%u", &a, &b, &c) != 3 || a > 255 || b > 255 ||
      c > 255) {
    return false;
  }
  v = {static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(c)};
  return true;
}

void print_header(const image::Header& h) {
  std::printf("board %u, load 0x%08x, payload %u bytes, version %u.%u.%u, crc32 0x%08x\nsha256 ",
              h.board_id, h.load_address, h.image_size, h.version.major, h.version.minor,
              h.version.patch, h.payload_crc32);
  for (const auto b : h.payload_sha256)
    std::printf("%02x", b);
  std::printf("\n");
}

int usage() {
  std::fprintf(stderr,
               "usage: vergence-image-tool stamp IN.bin OUT.bin HEADER.bin X.Y.Z NAME\n"
               "       vergence-image-tool check IMAGE.bin\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const std::string_view cmd = argv[1];
  std::vector<std::uint8_t> bytes;
  if (!read_file(argv[2], bytes)) {
    std::fprintf(stderr, "vergence-image-tool: cannot read %s\n", argv[2]);
    return 1;
  }
  if (cmd == "stamp" && argc == 7) {
    image::Version v;
    if (!parse_version(argv[5], v)) {
      std::fprintf(stderr, "vergence-image-tool: version '%s' is not MAJOR.MINOR.PATCH\n", argv[5]);
      return 1;
    }
    // objcopy ends the binary at the last loaded byte; the slot wants whole words.
    while (bytes.size() % 4 != 0)
      bytes.push_back(0xFF);
    const image::Check c = image::stamp(bytes, kSlot, v, argv[6]);
    if (c != image::Check::ok) {
      std::fprintf(stderr, "vergence-image-tool: %s: cannot stamp: %s\n", argv[2],
                   std::string(image::to_string(c)).c_str());
      return 1;
    }
    if (!write_file(argv[3], bytes) ||
        !write_file(argv[4], std::span<const std::uint8_t>(bytes).first(image::kHeaderAreaBytes))) {
      std::fprintf(stderr, "vergence-image-tool: cannot write %s or %s\n", argv[3], argv[4]);
      return 1;
    }
    print_header(image::decode(bytes).header);
    return 0;
  }
  if (cmd == "check" && argc == 3) {
    // The bootloader's own check, vector table included.
    const auto d = image::check_image(bytes, image::kHeadControllerTarget);
    if (d.check == image::Check::ok || d.check >= image::Check::wrong_board) {
      print_header(d.header);
    }
    if (d.check != image::Check::ok) {
      std::fprintf(stderr, "vergence-image-tool: %s: %s\n", argv[2],
                   std::string(image::to_string(d.check)).c_str());
      return 1;
    }
    std::printf("%s: valid image\n", argv[2]);
    return 0;
  }
  return usage();
}
