// Fuzz target: an HTTP request's target as the live server maps it to one of the dashboard's
// files (live::resolve_www_file, docs/live.md). It must never throw, crash or hang, and what it
// names must be a regular file inside the root, however the target spells its way out (.., %2e,
// links, NUL, backslashes).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "vergence/live/server.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

const fs::path& base() {
  static const fs::path b =
      fs::temp_directory_path() / ("vergence-fuzz-www-" + std::to_string(::getpid()));
  return b;
}

// A root with a page, a folder, a link out of it and a secret beside it; made once, removed at
// exit.
const fs::path& root() {
  static const fs::path r = [] {
    const fs::path& base = ::base();
    std::error_code ec;
    fs::remove_all(base, ec);
    fs::create_directories(base / "www" / "css");
    std::ofstream{base / "www" / "index.html"} << "page";
    std::ofstream{base / "www" / "css" / "style.css"} << "css";
    std::ofstream{base / "secret.txt"} << "secret";
    fs::create_symlink(base / "secret.txt", base / "www" / "out.txt", ec);
    std::atexit([] {
      std::error_code ignored;
      fs::remove_all(::base(), ignored);
    });
    return fs::canonical(base / "www");
  }();
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view target{reinterpret_cast<const char*>(data), size};
  const fs::path file = vergence::live::resolve_www_file(root(), target);
  if (file.empty()) return 0;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) std::abort();
  const fs::path canonical = fs::canonical(file, ec);
  if (ec) std::abort();
  const std::string r = root().string() + "/";
  if (canonical.string().compare(0, r.size(), r) != 0) std::abort();  // outside the root
  return 0;
}
