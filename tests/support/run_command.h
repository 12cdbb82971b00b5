// Test support: run a program and capture its exit status, stdout and stderr.
#pragma once

#include <string>
#include <vector>

namespace appfab::testing {

struct CommandResult {
  int exit_code = -1;  // the program's exit status; 128+N when killed by signal N
  std::string out, err;
};

// Runs argv[0] (a path) with the given arguments, no shell involved, stdin from /dev/null.
CommandResult run_command(const std::vector<std::string>& argv);

// Path of an executable built into the build tree's bin/ ($APPFAB_BIN_DIR overrides it).
std::string bin_path(const std::string& name);

// Path of the `appfab` command line (bin_path("appfab"), looked up once).
const std::string& appfab();

}  // namespace appfab::testing
