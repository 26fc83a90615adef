// Robot parameters from YAML (config/robot/*.yaml; the schema is documented in
// config/robot/default.yaml itself). Every key is checked: a missing required key, a value of
// the wrong type or out of range, and an unknown key (a typo) are all errors that name the file,
// the line, the key path and what was expected.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "vergence/plant/params.hpp"

namespace vergence::plant {

class ConfigError : public std::runtime_error {
 public:
  // line is 1-based; 0 when unknown.
  ConfigError(std::string file, int line, std::string key, std::string expected);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }  // e.g. "axes.pan.motor.resistance_ohm"
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string expected_;
};

// Reads and checks a robot file. Throws ConfigError (also when the file cannot be read).
RobotParams load_robot_config(const std::filesystem::path& path);

// The same from text; `source_name` is what errors call the file.
RobotParams parse_robot_config(std::string_view yaml_text, std::string_view source_name);

// The default robot file of a source tree (config/robot/default.yaml).
std::filesystem::path default_robot_config_path(const std::filesystem::path& source_dir);

}  // namespace vergence::plant
