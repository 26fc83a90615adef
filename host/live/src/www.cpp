// The dashboard's files (host/live/www) as the live server serves them: where they are, which
// file a request names (never one outside the root), and what type it is.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <string>
#include <system_error>
#include <utility>

#include "vergence/live/server.hpp"

namespace vergence::live {
namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX decoded; false when an escape is malformed.
bool percent_decode(std::string_view in, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = hex_value(in[i + 1]);
    const int lo = hex_value(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return true;
}

// Whether `p` (both canonical) is `root` or below it.
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin();
  auto q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (q == p.end() || *r != *q) return false;
  }
  return true;
}

}  // namespace

fs::path default_www_root() {
  if (const char* env = std::getenv("VERGENCE_WWW_DIR"); env != nullptr && *env != '\0')
    return fs::path{env};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "vergence" / "www";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return fs::path{VERGENCE_SOURCE_WWW_DIR};
}

fs::path resolve_www_file(const fs::path& root, std::string_view target) {
  if (root.empty()) return {};
  const auto query = target.find_first_of("?#");
  if (query != std::string_view::npos) target = target.substr(0, query);
  std::string path;
  if (!percent_decode(target, path)) return {};
  if (path.empty() || path.front() != '/') return {};
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) return {};
  // Every segment a plain name: no "..", no ".", no empty ones but a trailing "/".
  std::string relative;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string_view segment = std::string_view{path}.substr(start, end - start);
    if (segment == ".." || segment == ".") return {};
    if (segment.empty() && end != path.size()) return {};
    if (!segment.empty()) {
      if (!relative.empty()) relative += '/';
      relative += segment;
    }
    start = end + 1;
  }
  if (relative.empty() || path.back() == '/')
    relative += relative.empty() ? "index.html" : "/index.html";
  std::error_code ec;
  const fs::path canonical_root = fs::canonical(root, ec);
  if (ec) return {};
  const fs::path file = fs::canonical(canonical_root / relative, ec);
  if (ec || !inside(canonical_root, file) || !fs::is_regular_file(file, ec)) return {};
  return file;
}

std::string_view www_content_type(const fs::path& file) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 8> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".json", "application/json"},
      {".txt", "text/plain; charset=utf-8"},
  }};
  const std::string ext = file.extension().string();
  for (const auto& t : kTypes) {
    if (t.first == ext) return t.second;
  }
  return "application/octet-stream";
}

}  // namespace vergence::live
