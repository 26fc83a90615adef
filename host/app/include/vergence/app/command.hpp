// The `vergence` executable is one CLI11 program whose subcommands (head, run, calibrate,
// merge, ...) each live in their own file, host/app/src/cmd_<name>.cpp. A file registers its
// subcommand with a static CommandRegistration, so adding a command never edits main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace vergence::app {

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
  int exit_code = 1;
};

}  // namespace vergence::app
