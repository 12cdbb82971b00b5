// appfab — the command line. Subcommands live one per noun in this folder (cli.h).
#include <glog/logging.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <new>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/core/version.h"
#include "cli.h"
#include "numbers.h"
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
  cli::guard_number_options(app);  // no wrapped negatives, no NaN, in any option (numbers.h)

  // Ceres logs through glog: a failed evaluation prints dozens of lines of parameter dumps on
  // stderr before appfab's own message. The fitters report every failure as an appfab::Error, so
  // only glog's FATAL (an abort inside Ceres) stays; APPFAB_GLOG=1 keeps glog's default.
  if (const char* keep = std::getenv("APPFAB_GLOG"); !(keep && std::string(keep) == "1")) {
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
  }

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
  } catch (const std::filesystem::filesystem_error& e) {
    // A file system call that no command wrapped (the commands name their option themselves).
    std::cerr << "appfab: error: '" << e.path1().string() << "': " << e.code().message() << std::endl;
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "appfab: error: out of memory: the request needs more memory than this machine can "
                 "give (make the problem smaller)"
              << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "appfab: internal error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
