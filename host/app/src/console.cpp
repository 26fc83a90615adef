#include "vergence/app/console.hpp"

#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <string>
#include <utility>

namespace vergence::app {
namespace {

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

constexpr const char* kClearLine = "\r\033[K";

}  // namespace

Console::Console(int fd) : terminal_{isatty(fd) != 0} {}

Console& Console::err() {
  static Console console{STDERR_FILENO};
  return console;
}

void Console::status(const std::string& line) {
  std::lock_guard lock{console_mutex()};
  if (terminal_) {
    std::fprintf(stderr, "%s%s", kClearLine, line.c_str());
    status_ = line;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Console::message(const char* format, ...) {
  char small[512];
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(small, sizeof small, format, args);
  va_end(args);
  std::string line;
  if (n >= 0 && static_cast<std::size_t>(n) < sizeof small) {
    line.assign(small, static_cast<std::size_t>(n));
  } else if (n >= 0) {
    line.resize(static_cast<std::size_t>(n) + 1);
    std::vsnprintf(line.data(), line.size(), format, again);
    line.resize(static_cast<std::size_t>(n));
  }
  va_end(again);
  {
    std::lock_guard lock{console_mutex()};
    if (!status_.empty()) std::fputs(kClearLine, stderr);
    std::fputs(line.c_str(), stderr);
    std::fputc('\n', stderr);
    if (!status_.empty()) std::fputs(status_.c_str(), stderr);
    std::fflush(stderr);
  }
  // A message printed by the tap itself (a sink it feeds) is not tapped again.
  thread_local bool in_tap = false;
  std::lock_guard tap_lock{tap_mutex_};
  if (!tap_ || in_tap) return;
  in_tap = true;
  try {
    tap_(line);
  } catch (...) {
    in_tap = false;
    throw;
  }
  in_tap = false;
}

void Console::set_tap(std::function<void(const std::string&)> tap) {
  std::lock_guard tap_lock{tap_mutex_};
  tap_ = std::move(tap);
}

void Console::end_status() {
  std::lock_guard lock{console_mutex()};
  if (!status_.empty()) std::fputc('\n', stderr);
  status_.clear();
  std::fflush(stderr);
}

}  // namespace vergence::app
