// The standard-error console of a long command: one status line (the progress of a run, of a
// flash) that a terminal redraws in place, and messages (warnings, notes) that always stand on
// lines of their own. On a terminal a message first clears the status line, is printed with its
// newline, and the status line is drawn again below it; elsewhere (a log file, a pipe) every
// status line is an ordinary line and nothing is redrawn.
#pragma once

#include <cstdarg>
#include <functional>
#include <mutex>
#include <string>

namespace vergence::app {

class Console {
 public:
  // The process' stderr console.
  static Console& err();

  // Replaces the status line (no newline in `line`).
  void status(const std::string& line);
  // Prints one message on its own line (printf-style, a newline is added).
  [[gnu::format(printf, 2, 3)]] void message(const char* format, ...);
  // Ends the status line: a terminal keeps it and moves to a new line; nothing is redrawn after.
  void end_status();
  // Hands every message() line (not the status line) to `tap` too, after it is printed, outside
  // the console's lock, on the caller's thread: a run's recording keeps its log lines on /rosout.
  // Empty: none. Once set_tap returns, the previous tap is not called again.
  void set_tap(std::function<void(const std::string&)> tap);

  bool terminal() const { return terminal_; }

 private:
  explicit Console(int fd);
  bool terminal_;
  std::string status_;  // the status line drawn on the terminal now ("" when none)
  std::function<void(const std::string&)> tap_;
  std::recursive_mutex tap_mutex_;  // held while the tap runs and while it is replaced
};

}  // namespace vergence::app
