// The `appfab` command line's plumbing: one file per noun registers its subcommand here.
//
// Contract
//   A noun file defines `void register_<noun>(CLI::App& app, Globals& g)` and registers it with
//   APPFAB_CLI_COMMAND(order, register_<noun>); main() adds the subcommands in `order`.
//   Subcommand callbacks report failures by throwing appfab::Error; main() prints
//   "appfab: error: <message>" on stderr and exits 1. Usage errors (CLI11) exit 2.
//   Results go to stdout: human-readable text, or one JSON document with --json.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace appfab::cli {

struct Globals {
  bool quiet = false;  // --quiet: no progress lines
};

using Registrar = void (*)(CLI::App& app, Globals& globals);

struct CommandRegistration {
  CommandRegistration(int order, const char* name, Registrar registrar);
};

// Adds the standard --json flag to a subcommand.
CLI::Option* add_json_flag(CLI::App* sub, bool& json);

// Prints a JSON document (pretty, 2 spaces) followed by a newline on stdout.
void print_json(const nlohmann::json& doc);

}  // namespace appfab::cli

#define APPFAB_CLI_CONCAT2(a, b) a##b
#define APPFAB_CLI_CONCAT(a, b) APPFAB_CLI_CONCAT2(a, b)
#define APPFAB_CLI_COMMAND(order, fn)                                                                    \
  static const ::appfab::cli::CommandRegistration APPFAB_CLI_CONCAT(appfab_cli_reg_, __COUNTER__)(order, \
                                                                                                  #fn, fn)
