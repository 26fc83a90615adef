// Reading a YAML config file the way every host library reads one: each value checked for its
// type and range where it is read, and every problem named by file, line and key path —
// "plans/a.yaml:4: expected a finite number > 0, got '-1' (speed_mps)". The library's own error
// type carries the problem (a Reader is made with the function that throws it), so a caller
// catches NavError, ScenarioError, ... as before.
//
// The text is checked before yaml-cpp sees it: bounded in size and in nesting depth (yaml-cpp
// parses nested collections recursively, and a hostile file could exhaust the stack), and
// yaml-cpp's own exceptions become problems with the line they name.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace vergence::common::yaml {

// What is wrong with a file, and where.
struct Problem {
  std::string source;  // the file (or a name for text that came from elsewhere)
  int line = 0;        // 1-based; 0 when unknown
  std::string key;     // the key path, "rules[0].clearance_m"; empty for the whole document
  std::string what;    // "expected a finite number > 0, got '-1'"

  // "SOURCE[:LINE]: WHAT (KEY)"
  std::string message() const {
    return source + (line > 0 ? ":" + std::to_string(line) : std::string{}) + ": " + what +
           (key.empty() ? std::string{} : " (" + key + ")");
  }
};

// Throws the library's error for a problem. It must throw; if it returns, the Reader throws
// std::runtime_error with the problem's message.
using Thrower = void (*)(const Problem&);

// The range a number must lie in, and how to say it.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // min itself is outside
  bool max_open = false;

  static Range any() { return {}; }
  static Range at_least(double v) { return {v, std::numeric_limits<double>::infinity()}; }
  static Range above(double v) { return {v, std::numeric_limits<double>::infinity(), true, false}; }
  static Range between(double lo, double hi) { return {lo, hi}; }

  bool contains(double v) const {
    return std::isfinite(v) && (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  // "a finite number", "a finite number > 0", "a number in [0, 1]"
  std::string describe() const {
    const bool lo = std::isfinite(min), hi = std::isfinite(max);
    if (lo && hi)
      return "a number in " + std::string{min_open ? "(" : "["} + format(min) + ", " + format(max) +
             (max_open ? ")" : "]");
    if (lo) return "a finite number " + std::string{min_open ? "> " : ">= "} + format(min);
    if (hi) return "a finite number " + std::string{max_open ? "< " : "<= "} + format(max);
    return "a finite number";
  }
  static std::string format(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }
};

class Reader {
 public:
  Reader(std::string source, Thrower thrower) : source_(std::move(source)), thrower_(thrower) {}

  const std::string& source() const { return source_; }

  // Throws the problem at `node` (its line when it has one).
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& what) const {
    fail_at(line_of(node), key, what);
  }
  [[noreturn]] void fail_at(int line, const std::string& key, const std::string& what) const {
    const Problem p{source_, line, key, what};
    thrower_(p);
    throw std::runtime_error{p.message()};  // a thrower that did not throw
  }

  static int line_of(const YAML::Node& node) {
    if (!node.IsDefined()) return 0;
    const YAML::Mark mark = node.Mark();
    return mark.is_null() ? 0 : mark.line + 1;
  }

  // How a value is shown in a message: 'text' (cut at 40 characters), "a map", "a list".
  static std::string shown(const YAML::Node& node) {
    if (!node.IsDefined()) return "nothing";
    if (node.IsScalar()) {
      std::string text = node.Scalar();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return "'" + text + "'";
    }
    if (node.IsMap()) return "a map";
    if (node.IsSequence()) return "a list";
    return "nothing";
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  // Parses `text`: at most max_bytes, at most max_depth levels of nesting, valid YAML, not
  // empty (`what_it_is`: "a plan", for the messages).
  YAML::Node load(const std::string& text, std::size_t max_bytes, int max_depth,
                  const std::string& what_it_is) const {
    if (text.size() > max_bytes)
      fail_at(0, "",
              "expected " + what_it_is + " under " + size_text(max_bytes) + ", got " +
                  std::to_string(text.size()) + " bytes");
    check_depth(text, max_depth);
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail_at(e.mark.is_null() ? 0 : e.mark.line + 1, "", "not valid YAML: " + e.msg);
    }
    if (!root.IsDefined() || root.IsNull())
      fail_at(0, "", "the file is empty; expected " + what_it_is);
    return root;
  }

  // Every key of `map` is one of `allowed`; an unknown one is named with the list.
  void expect_keys(const YAML::Node& map, const std::string& path,
                   std::initializer_list<std::string_view> allowed) const {
    expect_keys_in(map, path, allowed);
  }
  // The same with the names in a container of string_views (a list kept for other uses too).
  template <class Names>
  void expect_keys_in(const YAML::Node& map, const std::string& path, const Names& allowed) const {
    for (const auto& entry : map) {
      if (!entry.first.IsScalar())
        fail(entry.first, path, "expected plain keys, got " + shown(entry.first));
      const std::string key = entry.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const std::string_view a : allowed) {
          if (!list.empty()) list += ", ";
          list += a;
        }
        fail(entry.first, join(path, key), "unknown key; expected one of: " + list);
      }
    }
  }

  // The map `node` is; a missing or other node is a problem. (Every check here takes a node
  // that may be missing — yaml-cpp's node for an absent key — and calls it "nothing".)
  void expect_map(const YAML::Node& node, const std::string& key, const std::string& shape) const {
    if (!node.IsDefined() || !node.IsMap())
      fail(node, key, "expected " + shape + ", got " + shown(node));
  }

  double number(const YAML::Node& node, const std::string& key, const Range& range) const {
    double value = 0.0;
    bool ok = node.IsDefined() && node.IsScalar();
    if (ok) {
      try {
        value = node.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !range.contains(value))
      fail(node, key, "expected " + range.describe() + ", got " + shown(node));
    return value;
  }

  long long integer(const YAML::Node& node, const std::string& key, long long min,
                    long long max) const {
    long long value = 0;
    bool ok = node.IsDefined() && node.IsScalar();
    if (ok) {
      try {
        value = node.as<long long>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || value < min || value > max)
      fail(node, key,
           "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
               "], got " + shown(node));
    return value;
  }

  bool boolean(const YAML::Node& node, const std::string& key) const {
    bool value = false;
    if (!node.IsDefined() || !node.IsScalar() || !YAML::convert<bool>::decode(node, value))
      fail(node, key, "expected true or false, got " + shown(node));
    return value;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined() || !node.IsScalar() || node.Scalar().empty())
      fail(node, key, "expected a non-empty string, got " + shown(node));
    return node.Scalar();
  }

  // One of the named values: choice(n, "mode", {{"continuous", a}, {"steps", b}}).
  template <class T>
  T choice(const YAML::Node& node, const std::string& key,
           std::initializer_list<std::pair<std::string_view, T>> options) const {
    const std::string value = node.IsDefined() && node.IsScalar() ? node.Scalar() : std::string{};
    for (const auto& [name, v] : options)
      if (name == value) return v;
    std::string list;
    std::size_t k = 0;
    for (const auto& o : options) {
      list += (k == 0 ? "" : k + 1 == options.size() ? " or " : ", ") + std::string{o.first};
      ++k;
    }
    fail(node, key, "expected " + list + ", got " + shown(node));
  }

 private:
  static std::string size_text(std::size_t bytes) {
    if (bytes % (1U << 20U) == 0) return std::to_string(bytes >> 20U) + " MiB";
    if (bytes % (1U << 10U) == 0) return std::to_string(bytes >> 10U) + " KiB";
    return std::to_string(bytes) + " bytes";
  }

  void check_depth(const std::string& text, int max_depth) const {
    int flow_depth = 0, line = 1, dashes = 0;
    bool line_start = true;
    for (const char c : text) {
      if (c == '\n') {
        ++line;
        dashes = 0;
        line_start = true;
        continue;
      }
      if (c == '[' || c == '{') ++flow_depth;
      if (c == ']' || c == '}') flow_depth = std::max(0, flow_depth - 1);
      if (line_start && c == '-') ++dashes;
      if (line_start && c != '-' && c != ' ') line_start = false;
      if (flow_depth > max_depth || dashes > max_depth)
        fail_at(line, "", "expected at most " + std::to_string(max_depth) + " levels of nesting");
    }
  }

  std::string source_;
  Thrower thrower_;
};

}  // namespace vergence::common::yaml
