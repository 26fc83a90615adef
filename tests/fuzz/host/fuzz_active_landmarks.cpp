// Fuzz target: any bytes given to the prior-knowledge (landmark) file reader give either the
// landmarks, every position finite and every label unique and non-empty, or an ActiveError —
// never a crash, a hang, another exception or a sanitizer report.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "vergence/active/landmark_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::vector<vergence::active::Landmark> landmarks =
        vergence::active::parse_landmarks(text, "fuzz.yaml");
    std::set<std::string> labels;
    for (const auto& l : landmarks) {
      if (l.label.empty() || !labels.insert(l.label).second || !l.position.allFinite())
        std::abort();
    }
  } catch (const vergence::active::ActiveError&) {
  }
  return 0;
}
