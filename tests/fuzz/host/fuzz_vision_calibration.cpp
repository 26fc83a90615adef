// Fuzzes the calibration-file parsers (host/vision): the stereo model and the head geometry.
// Any input must either load or throw VisionError.
#include "vergence/vision/camera.hpp"
#include "vergence/vision/error.hpp"
#include "vergence/vision/head.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)vergence::vision::parse_stereo_model(text, "fuzz.yaml");
  } catch (const vergence::vision::VisionError&) {
  }
  try {
    (void)vergence::vision::parse_head_model(text, "fuzz.yaml");
  } catch (const vergence::vision::VisionError&) {
  }
  return 0;
}
