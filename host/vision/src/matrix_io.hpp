// Internal to host/vision: reading an opencv-matrix node of a FileStorage file safely.
#pragma once

#include <exception>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <string>
#include <utility>

#include "vergence/vision/error.hpp"

namespace vergence::vision {

// Opens FileStorage YAML text (with or without its "%YAML:1.0" line) for reading. The text is
// checked first — by the common YAML reader (at most 1 MiB, bounded nesting, valid YAML, a map
// of keys: "SOURCE:LINE: not valid YAML: ..."), then for the subset OpenCV writes (printable
// ASCII, key: value lines, lists of numbers) — because OpenCV's own parser loops forever on some
// corrupt inputs (found by fuzz_vision_calibration) and lets std::length_error out on others.
// Throws VisionError naming the source, the line and what is wrong.
cv::FileStorage open_filestorage_text(const std::string& text, const std::string& source);

// Runs parse() (a reader of FileStorage content) so that whatever OpenCV's parser throws becomes
// a VisionError naming the file: it reports malformed content by throwing cv::Exception from
// reads as well as from open(), and lets std::length_error and std::bad_alloc out of hostile
// sizes.
template <class Parse>
auto parse_filestorage(const std::string& source, Parse&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const cv::Exception& e) {
    throw VisionError(source + ": malformed OpenCV FileStorage content (" + e.err + ")");
  } catch (const VisionError&) {
    throw;
  } catch (const std::exception& e) {
    throw VisionError(source + ": malformed OpenCV FileStorage content (" + e.what() + ")");
  }
}

// Reads fs[key] as a single-channel matrix of one of `shapes` (rows, cols), converted to
// CV_64F with finite entries. The node's declared rows, cols, dt and data length are checked
// before OpenCV allocates anything. Throws VisionError naming source, key and `expected`.
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& source, const std::string& key,
                    std::initializer_list<std::pair<int, int>> shapes, const std::string& expected);

}  // namespace vergence::vision
