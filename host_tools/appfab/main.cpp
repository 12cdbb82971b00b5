// appfab — the command line. Subcommands live one per noun in this folder (cli.h).
#include <algorithm>
#include <iostream>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/core/version.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {
struct Entry {
  int order;
  const char* name;
  Registrar registrar;
};
std::vector<Entry>& registry() {
  static std::vector<Entry> entries;
  return entries;
}
}  // namespace

CommandRegistration::CommandRegistration(int order, const char* name, Registrar registrar) {
  registry().push_back({order, name, registrar});
}

CLI::Option* add_json_flag(CLI::App* sub, bool& json) {
  return sub->add_flag("--json", json, "Print the result as one JSON document on stdout");
}

void print_json(const nlohmann::json& doc) { std::cout << doc.dump(2) << std::endl; }

}  // namespace appfab::cli

int main(int argc, char** argv) {
  using namespace appfab;
  CLI::App app{
      "appfab — computational appearance fabrication: measure translucent materials, fit "
      "their optics, compute pigment recipes, design steganographic lenses and toolpaths.",
      "appfab"};
  app.set_version_flag("--version", std::string("appfab ") + version() + " (git " + git_revision() + ")");
  app.require_subcommand(0, 1);
  cli::Globals globals;
  app.add_flag("-q,--quiet", globals.quiet, "No progress lines on stderr");

  auto& entries = cli::registry();
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& e : entries) e.registrar(app, globals);

  app.parse_complete_callback([&] {
    if (globals.quiet) Progress::set_global_enabled(false);
    // Before any command runs: no output may replace one of its inputs (outputs.h).
    cli::check_outputs_spare_inputs(app);
  });
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::cerr << "appfab: a subcommand is required\n" << app.help();
      return 2;
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the usage error on stderr
    return 2;
  } catch (const Error& e) {
    std::cerr << "appfab: error: " << e.what() << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "appfab: internal error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
