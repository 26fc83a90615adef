// Running the `vergence` executable from a test as a user would, and reading what it printed.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace vergence::app::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in{p};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `exe args` through the shell (so globs in quotes reach the program as they are), with stdout
// and stderr captured in files under `scratch`.
inline CliResult run_cli(const std::string& exe, const std::string& args,
                         const std::filesystem::path& scratch) {
  const std::string cmd = exe + " " + args + " > " + (scratch / "stdout").string() + " 2> " +
                          (scratch / "stderr").string();
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(scratch / "stdout");
  r.err = slurp(scratch / "stderr");
  return r;
}

}  // namespace vergence::app::testing
