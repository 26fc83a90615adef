// The one exception type of vergence_vision. Its message always names what was wrong: the file,
// the key and what was expected, or the image and why it could not be used.
#pragma once

#include <stdexcept>
#include <string>

namespace vergence::vision {

class VisionError : public std::runtime_error {
 public:
  explicit VisionError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace vergence::vision
