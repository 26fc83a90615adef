// The main() of a headlink tool: runs it and turns an escaping exception into a message on
// stderr ("NAME: what") and exit code 1.
#pragma once

#include <cstdio>
#include <exception>

namespace headlink::tools {

inline int run_tool(const char* name, int (*tool)(int, char**), int argc, char** argv) {
  try {
    return tool(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: unexpected error\n", name);
  }
  return 1;
}

}  // namespace headlink::tools
