// vergence — the host application. Subcommands register themselves (see command.hpp).
#include <algorithm>
#include <cstdio>
#include <exception>

#include "vergence/app/command.hpp"

namespace vergence::app {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

CommandRegistration::CommandRegistration(std::string name, CommandSetup setup) {
  command_registry().push_back({std::move(name), std::move(setup)});
}

}  // namespace vergence::app

int main(int argc, char** argv) {
  using vergence::app::command_registry;
  CLI::App app{
      "vergence — the host application of the Vergence active-vision robot.\n"
      "Run 'vergence <command> --help' for the options of one command."};
  app.name("vergence");
  app.require_subcommand(1);
  app.set_version_flag("--version", "vergence 0.1.0");

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& entry : registry)
    entry.setup(app);

  using vergence::app::code;
  using vergence::app::Exit;
  if (argc <= 1) {  // `vergence` alone: the help, and the usage code (nothing was done)
    std::fputs(app.help().c_str(), stderr);
    return code(Exit::usage);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end with CLI11's success code; every other parse error is usage.
    const int rc = app.exit(e);
    return rc == 0 ? code(Exit::ok) : code(Exit::usage);
  } catch (const vergence::app::CommandError& e) {
    const auto* sub = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    std::fprintf(stderr, "vergence %s: %s\n", sub ? sub->get_name().c_str() : "",
                 e.message.c_str());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vergence: %s\n", e.what());
    return code(Exit::failure);
  }
  return 0;
}
