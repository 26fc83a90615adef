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
  app.require_subcommand(1);
  app.set_version_flag("--version", "vergence 0.1.0");

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& entry : registry)
    entry.setup(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const vergence::app::CommandError& e) {
    const auto* sub = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front();
    std::fprintf(stderr, "vergence %s: %s\n", sub ? sub->get_name().c_str() : "",
                 e.message.c_str());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vergence: %s\n", e.what());
    return 1;
  }
  return 0;
}
