// The `vergence` executable is one CLI11 program whose subcommands (head, run, calibrate,
// merge, ...) each live in their own file, host/app/src/cmd_<name>.cpp. A file registers its
// subcommand with a static CommandRegistration, so adding a command never edits main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace vergence::app {

// The exit codes of every `vergence` command (docs/run-outputs.md, "Exit codes"). A script can
// rely on them: 0 means the job was done, and each other value names one kind of failure.
enum class Exit : int {
  ok = 0,
  failure = 1,      // the job itself failed (a merge that did not converge, an I/O error)
  usage = 2,        // bad usage or a bad input file: nothing was started
  device = 3,       // the head controller was lost, did not answer, faulted or refused
  interrupted = 4,  // stopped by SIGINT or SIGTERM; what was known so far was written
};

constexpr int code(Exit e) {
  return static_cast<int>(e);
}

// Adds one subcommand (and its options and callback) to the top-level app.
using CommandSetup = std::function<void(CLI::App& top)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

// All registered subcommands, in registration order (sorted by name when the app is built).
std::vector<CommandEntry>& command_registry();

struct CommandRegistration {
  CommandRegistration(std::string name, CommandSetup setup);
};

// Thrown by a command to end with a clear message and a non-zero exit code; main prints
// "vergence <command>: <message>" on stderr and exits with `exit_code`.
struct CommandError {
  std::string message;
  int exit_code = code(Exit::failure);
};

// The three kinds a command throws most, by name.
inline CommandError usage_error(std::string message) {
  return {std::move(message), code(Exit::usage)};
}
inline CommandError device_error(std::string message) {
  return {std::move(message), code(Exit::device)};
}
inline CommandError job_error(std::string message) {
  return {std::move(message), code(Exit::failure)};
}

}  // namespace vergence::app
