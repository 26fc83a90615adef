// headlink-spec: prints the protocol specification generated from the code (docs/protocol.md).
//   headlink-spec --output docs/protocol.md
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "run_tool.hpp"
#include "spec.hpp"

static int tool_main(int argc, char** argv) {
  CLI::App app{"Generate the headlink specification (Markdown) from the catalogue"};
  std::string output;
  app.add_option("-o,--output", output, "write to this file instead of standard output");
  CLI11_PARSE(app, argc, argv);
  const std::string text = headlink::spec::generate();
  if (output.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return 0;
  }
  std::ofstream out(output, std::ios::binary);
  out << text;
  if (!out) {
    std::fprintf(stderr, "headlink-spec: cannot write %s\n", output.c_str());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return headlink::tools::run_tool("headlink-spec", tool_main, argc, argv);
}
