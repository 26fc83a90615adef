// The shared YAML reader: every problem carries the file, the line and the key path, and is
// thrown as the caller's own error type.
#include "vergence/common/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

namespace yaml = vergence::common::yaml;

// A library's own error, as NavError or ScenarioError are.
struct OwnError : std::runtime_error {
  explicit OwnError(const yaml::Problem& p) : std::runtime_error{p.message()}, problem{p} {}
  yaml::Problem problem;
};

void throw_own(const yaml::Problem& p) {
  throw OwnError{p};
}

yaml::Problem problem_of(const std::string& text, auto&& read) {
  const yaml::Reader r{"cfg.yaml", throw_own};
  try {
    read(r, r.load(text, 1U << 16U, 8, "a config"));
  } catch (const OwnError& e) {
    return e.problem;
  }
  ADD_FAILURE() << "no error for: " << text;
  return {};
}

TEST(YamlReader, ANumberOutOfItsRangeNamesFileLineKeyAndValue) {
  const auto p = problem_of("a: 1\nrate_hz: -3\n", [](const yaml::Reader& r, const YAML::Node& n) {
    r.number(n["rate_hz"], "rate_hz", yaml::Range::above(0.0));
  });
  EXPECT_EQ(p.source, "cfg.yaml");
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(p.key, "rate_hz");
  EXPECT_EQ(p.message(), "cfg.yaml:2: expected a finite number > 0, got '-3' (rate_hz)");
}

TEST(YamlReader, RangesSayWhatTheyAccept) {
  EXPECT_EQ(yaml::Range::any().describe(), "a finite number");
  EXPECT_EQ(yaml::Range::at_least(0).describe(), "a finite number >= 0");
  EXPECT_EQ(yaml::Range::between(0, 1).describe(), "a number in [0, 1]");
  EXPECT_TRUE(yaml::Range::between(0, 1).contains(1.0));
  EXPECT_FALSE(yaml::Range::above(0).contains(0.0));
  EXPECT_FALSE(yaml::Range::any().contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(yaml::Range::any().contains(std::numeric_limits<double>::infinity()));
}

TEST(YamlReader, WrongTypesAreShownAsWhatTheyAre) {
  const auto list = problem_of("x: [1, 2]\n", [](const yaml::Reader& r, const YAML::Node& n) {
    r.number(n["x"], "x", yaml::Range::any());
  });
  EXPECT_NE(list.what.find("got a list"), std::string::npos) << list.what;
  const auto word = problem_of("x: fast\n", [](const yaml::Reader& r, const YAML::Node& n) {
    r.integer(n["x"], "x", 1, 10);
  });
  EXPECT_EQ(word.what, "expected an integer in [1, 10], got 'fast'");
  const auto flag = problem_of(
      "x: maybe\n", [](const yaml::Reader& r, const YAML::Node& n) { r.boolean(n["x"], "x"); });
  EXPECT_EQ(flag.what, "expected true or false, got 'maybe'");
}

TEST(YamlReader, ChoicesAndUnknownKeysListWhatIsAllowed) {
  enum class Mode { a, b, c };
  const auto p = problem_of("mode: d\n", [](const yaml::Reader& r, const YAML::Node& n) {
    r.choice<Mode>(n["mode"], "mode", {{"a", Mode::a}, {"b", Mode::b}, {"c", Mode::c}});
  });
  EXPECT_EQ(p.what, "expected a, b or c, got 'd'");
  const auto k = problem_of("mode: a\nmood: b\n", [](const yaml::Reader& r, const YAML::Node& n) {
    r.expect_keys(n, "", {"mode", "rate_hz"});
  });
  EXPECT_EQ(k.key, "mood");
  EXPECT_EQ(k.line, 2);
  EXPECT_EQ(k.what, "unknown key; expected one of: mode, rate_hz");
  const yaml::Reader r{"cfg.yaml", throw_own};
  EXPECT_EQ(r.choice<Mode>(YAML::Load("b"), "mode", {{"a", Mode::a}, {"b", Mode::b}}), Mode::b);
}

TEST(YamlReader, TheTextIsCheckedBeforeYamlCppParsesIt) {
  const yaml::Reader r{"cfg.yaml", throw_own};
  try {
    r.load(std::string(70000, 'x'), 1U << 16U, 8, "a config");
    FAIL();
  } catch (const OwnError& e) {
    EXPECT_EQ(e.problem.what, "expected a config under 64 KiB, got 70000 bytes");
  }
  try {
    r.load(std::string(50, '[') + std::string(50, ']'), 1U << 16U, 8, "a config");
    FAIL();
  } catch (const OwnError& e) {
    EXPECT_NE(e.problem.what.find("at most 8 levels"), std::string::npos);
  }
  try {
    r.load("a: [1, 2\nb: 3\n", 1U << 16U, 8, "a config");
    FAIL();
  } catch (const OwnError& e) {
    EXPECT_EQ(e.problem.what.rfind("not valid YAML", 0), 0U) << e.problem.what;
    EXPECT_GT(e.problem.line, 0);
  }
  try {
    r.load("", 1U << 16U, 8, "a config");
    FAIL();
  } catch (const OwnError& e) {
    EXPECT_NE(e.problem.what.find("empty"), std::string::npos);
  }
}

TEST(YamlReader, AThrowerThatReturnsStillEndsTheRead) {
  const yaml::Reader r{"cfg.yaml", [](const yaml::Problem&) {}};
  EXPECT_THROW(r.number(YAML::Load("x"), "k", yaml::Range::any()), std::runtime_error);
}

}  // namespace
