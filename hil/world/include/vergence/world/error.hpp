// The one exception type of vergence_world; messages name the file, the key and what was
// expected.
#pragma once

#include <stdexcept>
#include <string>

namespace vergence::world {

class WorldError : public std::runtime_error {
 public:
  explicit WorldError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace vergence::world
