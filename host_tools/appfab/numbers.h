// Numbers on the `appfab` command line: one guard for every numeric option, and the parser the
// commands use for numbers inside text options (lists, tool specs, "inf").
//
// Contract
//   guard_number_options(app) walks app and all its subcommands (call it once, after every command
//   has registered) and adds a transform to each option bound to a number:
//     integer options ("INT", "UINT"): the text must be a decimal integer ([+-]digits; no '-' for an
//       unsigned option, where strtoull would wrap "-5" to 2^64 - 5); leading zeros are dropped (no
//       octal "010" = 8; no hexadecimal);
//     floating-point options ("FLOAT", lists included): NaN in any spelling ("nan", "-nan",
//       "nan(0x1)") is refused: no range check can reject it (every comparison with NaN is false).
//   A refused value is a usage error (CLI::ValidationError: "--photons: ..."; exit 2), like any
//   other value CLI11 cannot convert. Range checks of values that parse stay with the options
//   structs' validate() (appfab::Error, exit 1).
//   parse_number(text, option, allow_inf) parses one whole number from text (surrounding blanks
//   allowed): Error(kInvalidArgument) naming the option and the text for anything else, for NaN,
//   and for an infinity unless allow_inf ("inf", "infinity").
//   parse_numbers(text, option, count) splits text at commas and parses each (finite) number;
//   count > 0 demands exactly that many (the error says how many were given), 0 at least one.
//   usage_error(message) throws the CLI11 usage error for a missing or conflicting option that a
//   callback finds (CLI::RequiredError with `message` as it stands): main() prints it and exits 2,
//   as for a missing option CLI11 finds itself.
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>
#include <vector>

namespace appfab::cli {

void guard_number_options(CLI::App& app);

double parse_number(const std::string& text, const std::string& option, bool allow_inf = false);

std::vector<double> parse_numbers(const std::string& text, const std::string& option, std::size_t count = 0);

[[noreturn]] void usage_error(const std::string& message);

}  // namespace appfab::cli
