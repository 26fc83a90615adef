// A camera source that has no frames: for tests of the head alone (ClientRobot without cameras).
#pragma once

#include <optional>
#include <string>

#include "vergence/vision/sources.hpp"

namespace vergence::test {

class NoCameras final : public vision::CameraSource {
 public:
  std::optional<vision::StereoFrame> next() override { return std::nullopt; }
  std::string describe() const override { return "no cameras"; }
};

}  // namespace vergence::test
