// vm_make_image OUT MAJOR.MINOR.PATCH: writes a head-controller image of that version (a
// synthetic payload behind a valid header, tests/support/test_image.hpp) for the VM's
// `vergence head flash` case.
#include <cstdio>
#include <fstream>

#include "test_image.hpp"

int main(int argc, char** argv) {
  unsigned major = 0, minor = 0, patch = 0;
  if (argc != 3 || std::sscanf(argv[2], "%u.%u.%u", &major, &minor, &patch) != 3 || major > 255 ||
      minor > 255 || patch > 255) {
    std::fprintf(stderr, "usage: vm_make_image OUT MAJOR.MINOR.PATCH\n");
    return 2;
  }
  const auto img = vergence::boot::test::make_image(
      headlink::image::Version{static_cast<std::uint8_t>(major), static_cast<std::uint8_t>(minor),
                               static_cast<std::uint8_t>(patch)});
  std::ofstream out(argv[1], std::ios::binary);
  out.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
  return out ? 0 : 1;
}
