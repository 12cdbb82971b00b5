// appfab dilution --recipes r1.json [r2.json ...] [--sample-g 300] [--out plan.json] [--json]
// The hierarchical dilution plan of spec §3.8: JSON to --out, the printable step list on stdout.
#include "appfab/io/atomic_file.h"
#include "appfab/recipe/dilution.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

void register_dilution(CLI::App& app, Globals&) {
  auto* sub = app.add_subcommand("dilution",
                                 "Plan the hierarchical dilution (master batches, halvings, final mixes)");
  static std::vector<std::string> recipes;
  static std::string out;
  static std::string text_out;
  static bool json = false;
  static recipe::DilutionOptions options;
  reads(sub->add_option("--recipes", recipes, "Recipe files (appfab.recipe)")->required()->expected(1, -1));
  sub->add_option("--sample-g", options.sample_g, "Cured weight of each final sample, grams")
      ->capture_default_str();
  sub->add_option("--min-weighing-g", options.min_weighing_g, "Smallest weighing, grams")
      ->capture_default_str();
  sub->add_option("--balance-g", options.balance_g, "Balance accuracy, ± grams")->capture_default_str();
  writes(sub->add_option("--out", out, "Write the plan (appfab.dilution_plan JSON) here"));
  writes(sub->add_option("--text-out", text_out, "Also write the printable step list here"));
  add_json_flag(sub, json);
  sub->callback([] {
    std::vector<recipe::Recipe> rs;
    for (const auto& path : recipes) rs.push_back(recipe::read_recipe(path));
    const recipe::DilutionPlan plan = recipe::plan_dilutions(rs, options);
    nlohmann::json doc;
    to_json(doc, plan);
    OutputFiles written;  // both or neither
    if (!out.empty()) write_file_atomic(written.file(out), doc.dump(2) + "\n");
    if (!text_out.empty()) write_file_atomic(written.file(text_out), plan.to_text());
    written.commit();
    if (json)
      print_json(doc);
    else
      std::cout << plan.to_text();
  });
}

}  // namespace
APPFAB_CLI_COMMAND(60, register_dilution);
}  // namespace appfab::cli
