#include "vergence/app/console.hpp"

#include <unistd.h>

#include <cstdio>
#include <mutex>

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
  std::lock_guard lock{console_mutex()};
  if (!status_.empty()) std::fputs(kClearLine, stderr);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputc('\n', stderr);
  if (!status_.empty()) std::fputs(status_.c_str(), stderr);
  std::fflush(stderr);
}

void Console::end_status() {
  std::lock_guard lock{console_mutex()};
  if (!status_.empty()) std::fputc('\n', stderr);
  status_.clear();
  std::fflush(stderr);
}

}  // namespace vergence::app
