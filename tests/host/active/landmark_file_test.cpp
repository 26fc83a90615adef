// The prior-knowledge file reader: the `landmarks:` of a world file, without hil/world. A good
// file gives its landmarks in order; a malformed one an ActiveError that names the file, the line
// and the key that is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vergence/active/landmark_file.hpp"

namespace {

using vergence::active::ActiveError;
using vergence::active::Landmark;
using vergence::active::load_landmarks;
using vergence::active::parse_landmarks;

// The error a text gives, or "" when it parses.
std::string error_of(const std::string& text) {
  try {
    static_cast<void>(parse_landmarks(text, "w.yaml"));
  } catch (const ActiveError& e) {
    return e.what();
  }
  return {};
}

TEST(LandmarkFile, ReadsLabelsAndPositionsInOrderIgnoringTheSimulatorsKeys) {
  const std::vector<Landmark> l = parse_landmarks(
      "name: w\n"
      "textures: {plaster: {type: noise}}\n"
      "planes: [{name: floor}]\n"
      "landmarks:\n"
      "  - {label: target_a, position: [0.75, 1.5, 5.0], kind: known}\n"
      "  - {label: bench_1, position: [0.7, 0.45, 7.5], kind: obstacle, radius_m: 0.8}\n"
      "  - label: f01\n"
      "    position: [0.97, 1.1, 1.6]\n",
      "w.yaml");
  ASSERT_EQ(l.size(), 3U);
  EXPECT_EQ(l[0].label, "target_a");
  EXPECT_EQ(l[0].position, (vergence::slam::Vec3{0.75, 1.5, 5.0}));
  EXPECT_EQ(l[1].label, "bench_1");
  EXPECT_EQ(l[1].position, (vergence::slam::Vec3{0.7, 0.45, 7.5}));
  EXPECT_EQ(l[2].label, "f01");
}

TEST(LandmarkFile, AFileWithoutLandmarksHasNone) {
  EXPECT_TRUE(parse_landmarks("name: empty\n", "w.yaml").empty());
  EXPECT_TRUE(parse_landmarks("landmarks:\n", "w.yaml").empty());
}

TEST(LandmarkFile, TheShippedWorldsReadAsTheyAre) {
  const std::vector<Landmark> l =
      load_landmarks(std::filesystem::path{VERGENCE_CONFIG_DIR} / "worlds/corridor.yaml");
  ASSERT_FALSE(l.empty());
  EXPECT_EQ(l.front().label, "target_a");
  EXPECT_NO_THROW(static_cast<void>(
      load_landmarks(std::filesystem::path{VERGENCE_CONFIG_DIR} / "worlds/campus.yaml")));
}

TEST(LandmarkFile, ErrorsNameTheFileTheLineAndTheKey) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"landmarks: [{position: [0, 0, 1]}]\n",
       "w.yaml:1: expected a label, got nothing (landmarks[0].label)"},
      {"landmarks:\n  - {label: a}\n",
       "w.yaml:2: expected a position [x, y, z] in metres, got nothing "
       "(landmarks[0].position)"},
      {"landmarks:\n  - {label: '', position: [0, 0, 1]}\n",
       "w.yaml:2: expected a non-empty string, got '' (landmarks[0].label)"},
      {"landmarks:\n  - {label: a, position: [0, 1]}\n",
       "w.yaml:2: expected a list of 3 numbers [x, y, z] in metres, got a list of 2 "
       "(landmarks[0].position)"},
      {"landmarks:\n  - {label: a, position: [0, x, 1]}\n",
       "w.yaml:2: expected a finite number, got 'x' (landmarks[0].position[1])"},
      {"landmarks:\n  - {label: a, position: [0, .nan, 1]}\n",
       "expected a finite number, got '.nan' (landmarks[0].position[1])"},
      {"landmarks:\n  - {label: a, position: [0, 0, 1]}\n  - {label: a, position: [1, 0, 1]}\n",
       "w.yaml:3: expected a unique label, got 'a', which landmarks[0] has (landmarks[1].label)"},
      {"landmarks:\n  - {label: a, position: [0, 0, 1], colour: red}\n",
       "unknown key; expected one of: label, position, kind, radius_m (landmarks[0].colour)"},
      {"landmarks:\n  - {label: a, position: [0, 0, 1], kind: wall}\n",
       "expected known or obstacle, got 'wall' (landmarks[0].kind)"},
      {"landmarks:\n  - {label: a, position: [0, 0, 1], radius_m: -1}\n",
       "expected a finite number >= 0, got '-1' (landmarks[0].radius_m)"},
      {"landmarks: {a: 1}\n",
       "w.yaml:1: expected a list of {label, position}, got a map (landmarks)"},
      {"landmarks: [7]\n",
       "expected a mapping {label, position, kind, radius_m}, got '7' (landmarks[0])"},
      {"- just a list\n", "w.yaml:1: expected a mapping with a landmarks: list, got a list"},
      {"landmarks: [\n", "w.yaml:2: not valid YAML"},
      {"", "w.yaml: the file is empty; expected a world file with landmarks:"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.text << "\n gave: " << e;
  }
}

TEST(LandmarkFile, AFileThatCannotBeReadIsNamed) {
  try {
    static_cast<void>(load_landmarks("/nonexistent/world.yaml"));
    FAIL() << "no error";
  } catch (const ActiveError& e) {
    EXPECT_NE(std::string{e.what()}.find("/nonexistent/world.yaml: does not exist"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(static_cast<void>(load_landmarks("/dev/zero")), ActiveError);
}

}  // namespace
