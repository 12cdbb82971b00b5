// appfab export mitsuba3|pbrt-v4 — a measured or mixed material as a renderer's scene: a homogeneous
// medium in a dielectric slab (or a given mesh), lit as the §3.4 instrument lights it
// (appfab/scene/export.h, docs/export.md).
#include <cmath>
#include <filesystem>
#include <iostream>

#include "appfab/core/error.h"
#include "appfab/fit/single.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/measurement.h"
#include "appfab/mesh/read.h"
#include "appfab/scene/export.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

struct ExportArgs {
  std::string measurement, recipe, pigments, out, mesh, colour = "spectrum", lighting = "reflectance45";
  double eta = 0;
  scene::ExportOptions o;
  bool json = false;
};

scene::SceneMaterial material_of(const ExportArgs& a) {
  if (a.measurement.empty() == a.recipe.empty())
    usage_error("export: give exactly one of --measurement, --recipe");
  if (!a.recipe.empty() && a.pigments.empty()) usage_error("export: --recipe needs --pigments");
  if (!a.measurement.empty()) {
    if (!a.pigments.empty()) usage_error("export: --pigments goes with --recipe, not --measurement");
    if (a.eta != 0) usage_error("export: --eta goes with --recipe (a measurement carries its own)");
    const Measurement m = read_measurement(a.measurement);
    const fit::ForwardModel model = fit::ForwardModel::at_eta(m.eta);  // §3.5.2 at the sample's index
    return scene::material_from_fit(m, fit::fit_material(model, m, fit::SingleFitOptions{}));
  }
  const fit::PigmentSet p = fit::read_pigments(a.pigments);
  const recipe::Recipe r = recipe::read_recipe(a.recipe);
  // The index: --eta, else the one the recipe was computed for (as `recipe predict`), else silicone.
  double eta = a.eta;
  if (eta == 0) {
    const auto it = r.prediction.find("eta");
    eta = it != r.prediction.end() && it->is_number() ? it->get<double>() : 1.41;
  }
  return scene::material_from_recipe(r, p, eta);
}

void run_export(ExportArgs& a, bool mitsuba) {
  a.o.colour = scene::parse_colour(a.colour);
  a.o.lighting = scene::parse_lighting(a.lighting);
  a.o.validate();
  const scene::SceneMaterial m = material_of(a);
  scene::SceneMesh mesh;
  if (!a.mesh.empty()) {
    const mesh::Solid solid = mesh::read_mesh(a.mesh);
    mesh = {solid.vertices, solid.faces};
  }
  const scene::SceneMesh* mesh_ptr = a.mesh.empty() ? nullptr : &mesh;
  // Mitsuba 3 reads a mesh from a file: <out>.ply beside the scene, named relative to it.
  const std::string ply_path = a.out + ".ply";
  const std::string text =
      mitsuba ? scene::mitsuba3_xml(m, a.o, mesh_ptr, std::filesystem::path(ply_path).filename().string())
              : scene::pbrt_v4_scene(m, a.o, mesh_ptr);
  OutputFiles written;  // the scene and its mesh, both or neither
  if (mitsuba && mesh_ptr != nullptr) write_file_atomic(written.file(ply_path), scene::ply_binary(mesh, a.o));
  write_file_atomic(written.file(a.out), text);
  written.commit();
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : m.bands)
    bands.push_back({{"centre_nm", b.centre_nm},
                     {"sigma_s_per_mm", b.sigma_s_per_mm},
                     {"sigma_a_per_mm", b.sigma_a_per_mm},
                     {"sigma_t_per_mm", b.sigma_t_per_mm()},
                     {"albedo", b.albedo()}});
  const nlohmann::json doc = {{"scene", a.out},
                              {"renderer", mitsuba ? "mitsuba3" : "pbrt-v4"},
                              {"material", m.name},
                              {"eta", m.eta},
                              {"thickness_mm", std::isfinite(m.thickness_mm) ? nlohmann::json(m.thickness_mm)
                                                                             : nlohmann::json(nullptr)},
                              {"slab_thickness_mm", m.slab_thickness_mm()},
                              {"mesh", a.mesh.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.mesh)},
                              {"mesh_triangles", mesh.triangles.size()},
                              {"scene_unit_mm", a.o.scene_unit_mm},
                              {"colour", a.colour},
                              {"lighting", a.lighting},
                              {"bands", bands}};
  if (a.json)
    print_json(doc);
  else
    std::cout << "wrote " << a.out << " (" << doc["renderer"].get<std::string>() << ", " << m.bands.size()
              << " bands, 1 scene unit = " << a.o.scene_unit_mm << " mm)\n";
}

void add_export(CLI::App* parent, const std::string& name, const std::string& what, bool mitsuba) {
  auto* sub = parent->add_subcommand(name, what);
  static ExportArgs args[2];
  ExportArgs& a = args[mitsuba ? 0 : 1];
  reads(sub->add_option("--measurement", a.measurement, "Measurement (appfab.measurement): fitted (§3.5.2)"));
  reads(
      sub->add_option("--recipe", a.recipe, "Recipe (appfab.recipe): its mix (eq. 3.13); needs --pigments"));
  reads(sub->add_option("--pigments", a.pigments, "Pigment set (appfab.pigments) of --recipe"));
  sub->add_option("--eta", a.eta, "Relative index of a --recipe's sample (0 = the recipe's, else 1.41)");
  writes(sub->add_option("--out", a.out,
                         mitsuba ? "Scene file (.xml; a --mesh goes to <out>.ply)" : "Scene file (.pbrt)")
             ->required(),
         mitsuba ? std::vector<std::string>{".ply"} : std::vector<std::string>{});
  sub->add_option("--scene-unit-mm", a.o.scene_unit_mm, "Millimetres per scene unit (1000: metres)")
      ->capture_default_str();
  sub->add_option("--colour", a.colour, "spectrum (the band centres) or rgb (at 610, 550, 465 nm)")
      ->capture_default_str();
  sub->add_option("--lighting", a.lighting, "reflectance45 (the LEDs at 45 deg) or beam (the §3.4 fibre)")
      ->capture_default_str();
  sub->add_option("--beam-radius-mm", a.o.beam_radius_mm, "Radius of the --lighting beam disk, mm")
      ->capture_default_str();
  sub->add_option("--slab-mm", a.o.slab_mm, "Side of the square slab, mm")->capture_default_str();
  sub->add_option("--view-mm", a.o.view_mm, "Side of the square the camera sees, mm")->capture_default_str();
  reads(sub->add_option("--mesh", a.mesh,
                        "An STL or OBJ mesh (mm) instead of the slab (lens design's lens.stl)"));
  sub->add_option("--width", a.o.width_px, "Image width, pixels")->capture_default_str();
  sub->add_option("--height", a.o.height_px, "Image height, pixels")->capture_default_str();
  sub->add_option("--spp", a.o.samples_per_pixel, "Samples per pixel")->capture_default_str();
  sub->add_option("--max-depth", a.o.max_depth, "Longest path, scattering events")->capture_default_str();
  add_json_flag(sub, a.json);
  sub->callback([&a, mitsuba] { run_export(a, mitsuba); });
}

void register_export(CLI::App& app, Globals&) {
  auto* ex = app.add_subcommand("export", "Export a material as a renderer's scene (Mitsuba 3, pbrt-v4)");
  ex->require_subcommand(1);
  add_export(ex, "mitsuba3", "Mitsuba 3 scene XML: homogeneous medium in a dielectric slab", true);
  add_export(ex, "pbrt-v4", "pbrt-v4 scene: homogeneous medium in a dielectric slab", false);
}

}  // namespace
APPFAB_CLI_COMMAND(95, register_export);
}  // namespace appfab::cli
