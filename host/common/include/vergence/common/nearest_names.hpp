// "Did you mean" hints for names the user typed: a scenario's labels and files, a head
// controller's parameters.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace vergence::common {

namespace detail {

// Levenshtein distance, for "did you mean" lists.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace detail

// "nearest: a, b" (up to three names close to `wrong` by edit distance), else "valid: ..." (the
// first eight), else "there are none": the hint of a cross-reference error.
inline std::string nearest_names(const std::string& wrong, std::vector<std::string> names) {
  if (names.empty()) return "there are none";
  std::stable_sort(names.begin(), names.end(), [&](const std::string& x, const std::string& y) {
    return detail::edit_distance(wrong, x) < detail::edit_distance(wrong, y);
  });
  const std::size_t close = std::max<std::size_t>(2, wrong.size() / 3);
  std::vector<std::string> shown;
  for (const auto& n : names) {
    if (detail::edit_distance(wrong, n) <= close && shown.size() < 3) shown.push_back(n);
  }
  const bool nearest = !shown.empty();
  if (!nearest) {
    shown.assign(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(
                                                    std::min<std::size_t>(names.size(), 8)));
  }
  std::string out = nearest ? "nearest: " : "valid: ";
  for (std::size_t i = 0; i < shown.size(); ++i)
    out += (i == 0 ? "" : ", ") + shown[i];
  if (!nearest && names.size() > shown.size()) out += ", ...";
  return out;
}

}  // namespace vergence::common
