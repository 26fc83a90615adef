// Reference metrics: every scenario's metrics.json as main produced it before a change that
// must not change behaviour (issue #17's restructuring, and every later one), kept in
// tests/system/reference/<scenario>.json and compared value by value, exactly. Only what the
// wall clock decides is left out (wall_time_s and real_time_factor, at any depth): every
// estimate-derived value — errors, NEES, counts, switches — must be bit-identical.
//
// A change that is meant to change the estimates writes new references in a commit of its own
// that says why: VERGENCE_WRITE_REFERENCE=1 ctest -L system (then review `git diff`).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace vergence::test {

inline bool wall_clock_key(const std::string& key) {
  return key == "wall_time_s" || key == "real_time_factor";
}

// Adds a failure for every value of `reference` that `actual` does not have exactly (path
// named: "vehicles.a.merge_translation_error_m"), and for every key `actual` has beyond it.
inline void expect_same_values(const nlohmann::json& reference, const nlohmann::json& actual,
                               const std::string& path) {
  if (reference.is_object() && actual.is_object()) {
    for (const auto& [key, value] : reference.items()) {
      if (wall_clock_key(key)) continue;
      const std::string at = path.empty() ? key : path + "." + key;
      if (!actual.contains(key)) {
        ADD_FAILURE() << at << ": in the reference, missing now";
        continue;
      }
      expect_same_values(value, actual[key], at);
    }
    for (const auto& [key, value] : actual.items())
      if (!wall_clock_key(key) && !reference.contains(key))
        ADD_FAILURE() << (path.empty() ? key : path + "." + key)
                      << ": new (not in the reference; write new references if it is meant)";
    return;
  }
  if (reference.is_array() && actual.is_array() && reference.size() == actual.size()) {
    for (std::size_t i = 0; i < reference.size(); ++i)
      expect_same_values(reference[i], actual[i], path + "[" + std::to_string(i) + "]");
    return;
  }
  EXPECT_EQ(reference, actual) << path << ": the reference has " << reference.dump(-1)
                               << ", this run " << actual.dump(-1);
}

// Compares a run's metrics.json with tests/system/reference/<name>.json, or writes that file
// when VERGENCE_WRITE_REFERENCE=1.
inline void expect_matches_reference(const std::string& name, const nlohmann::json& metrics) {
  const std::filesystem::path file = std::filesystem::path{VERGENCE_SOURCE_DIR} / "tests" /
                                     "system" / "reference" / (name + ".json");
  const char* write = std::getenv("VERGENCE_WRITE_REFERENCE");
  if (write != nullptr && std::string{write} == "1") {
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out{file};
    out << metrics.dump(2) << "\n";
    ASSERT_TRUE(out.good()) << file << ": cannot write";
    return;
  }
  std::ifstream in{file};
  ASSERT_TRUE(in.good()) << file << ": no reference metrics for " << name
                         << " (VERGENCE_WRITE_REFERENCE=1 writes them)";
  const nlohmann::json reference = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(reference.is_discarded()) << file << ": not JSON";
  SCOPED_TRACE(name + ": metrics.json against " + file.string());
  expect_same_values(reference, metrics, "");
}

}  // namespace vergence::test
