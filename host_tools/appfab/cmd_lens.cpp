// appfab lens design|simulate|example — steganographic lenses (spec ch. 4).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>

#include "appfab/cam/tool.h"
#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/heightmap.h"
#include "appfab/io/png.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "appfab/lens/mill_mode.h"
#include "appfab/mesh/solid.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

struct LensArgs {
  std::string source, target, out, lens, view_out, material;
  lens::LensSetup setup;
  lens::DesignOptions design;
  bool no_anneal = false, no_mesh = false, json = false, fresnel = false;
  int width = 0, height = 0, pupil_samples = 1, supersample = 2, example_size = 512;
  double pupil_mm = 4.0;
  std::uint64_t seed = 1;
  // Mill-aware design (mill_mode.h): --for mill --tool vbit:<deg>:<tip mm>.
  std::string for_process = "print", tool = "vbit:30:0.1";
  // Rough-surface view (rough.h, App. B Fig. B.2).
  double roughness_alpha = 0;
  int rough_samples = 16;
};

ImageF load_gray(const std::string& path) { return to_gray(read_png(path)); }

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

void run_design(LensArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.material.empty()) a.setup.ior = lens::ior_preset(a.material);
  a.design.anneal = !a.no_anneal;
  a.design.annealing.seed = a.seed;
  a.design.simulate.fresnel = a.fresnel;
  // The mill mode: a regular sample grid fine enough for the V-bit's opening (mill_mode.h).
  require(a.for_process == "print" || a.for_process == "mill",
          "--for = '" + a.for_process + "': must be print or mill");
  lens::MillOptions mill;
  if (a.for_process == "mill") {
    const cam::Tool tool = cam::parse_tool(a.tool);
    require(tool.kind == cam::ToolKind::kVBit,
            "--tool = '" + a.tool + "': the mill mode designs for a V-bit");
    mill.tool_angle_deg = tool.included_angle_deg;
    mill.tool_tip_flat_mm = tool.tip_flat_mm;
    const int q = lens::mill_samples_per_facet(a.setup, mill);
    a.design.heights.samples_per_facet = q;
    a.design.heights.transition_fraction = 1.0 / q;
  }
  a.setup.validate();
  a.design.validate();
  const ImageF source = load_gray(a.source), target = load_gray(a.target);
  // The result folder is built beside --out and renamed into place once complete (outputs.h): a
  // failed or killed run leaves no lens.json without its report.json.
  StagedFolder result(a.out, "--out", "lens.json");
  const std::filesystem::path dir(result.path());

  lens::DesignResult r = lens::design_lens(a.setup, source, target, a.design);
  nlohmann::json mill_doc;
  if (a.for_process == "mill") {
    const auto tm = std::chrono::steady_clock::now();
    lens::MillSummary ms;
    const double psnr_print = r.psnr_db, ssim_print = r.ssim;
    r.surface = lens::mill_surface(r.surface, mill, &ms);
    lens::SimulateOptions so = a.design.simulate;
    so.width_px = r.match.target.width;
    so.height_px = r.match.target.height;
    r.view = lens::simulate_view(r.surface, source, so).view;
    r.psnr_db = lens::psnr_db(r.view, r.match.target);
    r.ssim = lens::ssim(r.view, r.match.target);
    r.seconds["mill_mode"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - tm).count();
    mill_doc = {{"tool", a.tool},
                {"design_half_angle_deg", mill.design_half_angle_deg()},
                {"design_tip_flat_mm", mill.tool_tip_flat_mm + mill.flat_margin_mm},
                {"samples_per_facet", r.surface.per_facet},
                {"max_fill_mm", ms.max_fill_mm},
                {"raised_fraction", ms.raised_fraction},
                {"max_slope_deg", ms.max_slope_deg},
                {"psnr_db_before_opening", finite_or(psnr_print, 999.0)},
                {"ssim_before_opening", ssim_print}};
  }

  auto t_out = std::chrono::steady_clock::now();
  const lens::LensSurface& surf = r.surface;
  nlohmann::json mesh_doc;
  if (!a.no_mesh) {
    const auto tm = std::chrono::steady_clock::now();
    // The exact surface samples as a rectilinear grid, rows from the smallest y (mesh/solid.h).
    const int S = surf.samples;
    std::vector<double> xs(S), ys(S);
    std::vector<float> zs(static_cast<std::size_t>(S) * S);
    for (int k = 0; k < S; ++k) {
      xs[k] = surf.x_mm(k);
      ys[k] = surf.y_mm(S - 1 - k);
    }
    for (int j = 0; j < S; ++j)
      for (int i = 0; i < S; ++i) zs[static_cast<std::size_t>(j) * S + i] = surf.z(i, S - 1 - j);
    const mesh::Solid solid = mesh::build_grid_solid(xs, ys, zs);
    auto since = [](std::chrono::steady_clock::time_point t) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    };
    r.seconds["mesh_build"] = since(tm);
    constexpr double kStlMarginMm = 1.0;  // STL: every coordinate > 0 (positive octant)
    // The STL and OBJ bytes are formatted and written (atomically, fsync'ed) on another thread
    // while CGAL checks the solid, under names that say they are unchecked; only once every check
    // has passed are they renamed to lens.stl / lens.obj (a failed check removes them).
    const std::string stl_path = (dir / "lens.stl").string(), obj_path = (dir / "lens.obj").string();
    const std::string stl_unchecked = stl_path + ".unchecked", obj_unchecked = obj_path + ".unchecked";
    auto t_fmt = std::chrono::steady_clock::now();
    struct Staged {
      double seconds_format, seconds_write;
    };
    auto staged = std::async(std::launch::async, [&] {
      Staged st{};
      std::string stl = mesh::stl_binary_bytes(solid, {kStlMarginMm, kStlMarginMm, kStlMarginMm});
      std::string obj = mesh::obj_text(solid);
      st.seconds_format = since(t_fmt);
      const auto t_w = std::chrono::steady_clock::now();
      write_file_atomic(stl_unchecked, stl);
      write_file_atomic(obj_unchecked, obj);
      st.seconds_write = since(t_w);
      return st;
    });
    const auto t_check = std::chrono::steady_clock::now();
    const mesh::SolidCheck check = mesh::check_solid(solid);
    r.seconds["mesh_check"] = since(t_check);
    r.seconds["mesh_check_cgal_build"] = check.seconds_build;
    r.seconds["mesh_check_validity"] = check.seconds_validity;
    r.seconds["mesh_check_orientation_volume"] = check.seconds_orientation_volume;
    r.seconds["mesh_check_self_intersection"] = check.seconds_self_intersection;
    const auto t_wait = std::chrono::steady_clock::now();
    const Staged st = staged.get();
    r.seconds["mesh_format"] = st.seconds_format;
    r.seconds["mesh_write"] = st.seconds_write;
    r.seconds["mesh_wait_for_files"] = since(t_wait);
    if (!check.ok()) {
      std::error_code ignored;
      std::filesystem::remove(stl_unchecked, ignored);
      std::filesystem::remove(obj_unchecked, ignored);
    }
    mesh::require_valid_solid(check, stl_path);
    commit_temporary(stl_unchecked, stl_path);
    commit_temporary(obj_unchecked, obj_path);
    mesh_doc = {{"closed", check.closed},
                {"outward_oriented", check.outward},
                {"self_intersecting", check.self_intersecting},
                {"volume_mm3", check.volume_mm3},
                {"vertices", check.vertices},
                {"faces", check.faces},
                {"stl_offset_mm", kStlMarginMm}};
    r.seconds["mesh"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - tm).count();
  }
  lens::write_lens_files(dir.string(), a.setup, r.chosen, surf, &r);
  write_heightmap_png((dir / "heightmap.png").string(), surf.to_heightmap());
  write_png((dir / "view.png").string(), r.view);
  write_png((dir / "target.png").string(), r.match.target);
  write_png((dir / "mosaic.png").string(), r.mosaic);
  int max_overlap = 0;
  write_png((dir / "heatmap.png").string(),
            lens::patch_heatmap(a.setup, source.width, source.height, r.chosen, &max_overlap));
  write_png((dir / "surface.png").string(),
            lens::render_shaded(r.surface, std::min(1024, 4 * r.surface.samples)));
  r.seconds["outputs"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_out).count() -
                         (r.seconds.count("mesh") ? r.seconds["mesh"] : 0.0);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {
      {"format", "appfab.lens_report"},
      {"version", 1},
      {"psnr_db", finite_or(r.psnr_db, 999.0)},
      {"ssim", r.ssim},
      {"mosaic_psnr_db", finite_or(r.mosaic_psnr_db, 999.0)},
      {"seconds", total},
      {"seconds_by_stage", r.seconds},
      {"max_slope_deg", r.surface.max_slope_deg()},
      {"max_slope_deg_lenslets", r.surface.max_slope_deg(true)},
      {"thickness_mm_min", r.surface.min_z()},
      {"thickness_mm_max", r.surface.max_z()},
      {"energy_before", r.energy_before},
      {"energy_after", r.energy_after},
      {"annealing",
       {{"passes", r.annealing.passes},
        {"kept_passes", r.annealing.kept_passes},
        {"swaps_tried", r.annealing.swaps_tried},
        {"swaps_accepted", r.annealing.swaps_accepted},
        {"termination", r.annealing.termination}}},
      {"heights",
       {{"iterations", r.heights.iterations},
        {"converged", r.heights.converged},
        {"last_change_mm", r.heights.last_change_mm}}},
      {"matching", {{"tile_px", r.match.tile_px}, {"scores_evaluated", r.match.scores_evaluated}}},
      {"heatmap_max_overlap", max_overlap},
      {"facets", a.setup.facets},
      {"microfacets", a.setup.microfacets},
      {"seed", a.seed}};
  if (!mesh_doc.is_null()) report["mesh"] = mesh_doc;
  if (!mill_doc.is_null()) report["mill"] = mill_doc;
  write_file_atomic((dir / "report.json").string(), report.dump(2) + "\n");
  result.commit();
  if (a.json) {
    print_json(report);
  } else {
    std::cout << "lens: " << a.setup.facets << "x" << a.setup.facets << " facets, " << a.setup.microfacets
              << "x" << a.setup.microfacets << " micro-facets; PSNR " << report["psnr_db"].get<double>()
              << " dB, SSIM " << r.ssim << "; thickness " << r.surface.min_z() << ".." << r.surface.max_z()
              << " mm; energy " << r.energy_before << " -> " << r.energy_after << "; " << total
              << " s\nwritten: " << a.out << "\n";
  }
}

void run_simulate(LensArgs& a) {
  require_complete_lens(a.lens);
  const lens::LensFile lf = lens::read_lens_json(a.lens);
  const ImageF source = load_gray(a.source);
  ImageF target;
  lens::SimulateOptions so;
  so.fresnel = a.fresnel;
  so.pupil_samples = a.pupil_samples;
  so.supersample = a.supersample;
  so.pupil_mm = a.pupil_mm;
  so.seed = a.seed;
  so.roughness_alpha = a.roughness_alpha;
  so.rough_samples = a.rough_samples;
  if (!a.target.empty()) target = load_gray(a.target);
  so.width_px = a.width > 0 ? a.width : (!target.empty() ? target.width : 8 * lf.setup.facets);
  so.height_px = a.height > 0 ? a.height : (!target.empty() ? target.height : 8 * lf.setup.facets);
  const lens::SimulateResult r = lens::simulate_view(lf.surface, source, so);
  write_png(a.view_out, r.view);
  nlohmann::json doc = {{"view", a.view_out},
                        {"width_px", so.width_px},
                        {"height_px", so.height_px},
                        {"lost_fraction", r.lost_fraction}};
  if (!target.empty()) {
    if (target.width != so.width_px || target.height != so.height_px) {
      const ImageF t =
          lens::resample_area(target, 0, 0, static_cast<double>(target.width) / so.width_px,
                              static_cast<double>(target.height) / so.height_px, so.width_px, so.height_px);
      target = t;
    }
    doc["psnr_db"] = finite_or(lens::psnr_db(r.view, target), 999.0);
    doc["ssim"] = lens::ssim(r.view, target);
  }
  if (a.json) {
    print_json(doc);
  } else {
    std::cout << "view: " << a.view_out;
    if (doc.contains("psnr_db")) std::cout << "; PSNR " << doc["psnr_db"] << " dB, SSIM " << doc["ssim"];
    std::cout << "\n";
  }
}

void run_example(LensArgs& a) {
  require(a.example_size >= 8 && a.example_size <= lens::kMaxExampleSizePx, "--size", a.example_size,
          "must be in [8, 8192] pixels");
  make_directories(a.out, "--out");
  const std::filesystem::path dir(a.out);
  write_png((dir / "circles.png").string(), lens::random_circles(a.example_size, 4 * a.example_size, a.seed));
  write_png((dir / "panda.png").string(), lens::picture(a.example_size));
  std::cout << "written: " << (dir / "circles.png").string() << ", " << (dir / "panda.png").string() << "\n";
}

void add_setup_options(CLI::App* sub, LensArgs& a) {
  sub->add_option("--facets", a.setup.facets, "Facets per side, N")->capture_default_str();
  sub->add_option("--microfacets", a.setup.microfacets, "Micro-facets per facet side, m")
      ->capture_default_str();
  sub->add_option("--lens-mm", a.setup.lens_mm, "Lens side (mm)")->capture_default_str();
  sub->add_option("--source-gap-mm", a.setup.source_gap_mm, "Lens bottom to source (mm)")
      ->capture_default_str();
  sub->add_option("--eye-mm", a.setup.eye_mm, "Eye height above the lens bottom (mm)")->capture_default_str();
  sub->add_option("--ior", a.setup.ior, "Refractive index")->capture_default_str();
  sub->add_option("--material", a.material, "Refractive index preset: acrylic (1.49) or resin (1.47)");
  sub->add_option("--base-mm", a.setup.base_thickness_mm, "Thinnest point of the lens (mm)")
      ->capture_default_str();
  sub->add_option("--max-thickness-mm", a.setup.max_thickness_mm, "Thickest allowed point (mm)")
      ->capture_default_str();
  sub->add_option("--source-width-mm", a.setup.source_width_mm,
                  "Source image width (mm); 0: dpi or lens size");
  sub->add_option("--source-dpi", a.setup.source_dpi,
                  "Source image resolution (dpi), when no width is given");
  sub->add_option("--search-fraction", a.setup.search_fraction, "Search window / source width")
      ->capture_default_str();
}

void register_lens(CLI::App& app, Globals&) {
  auto* lens_cmd = app.add_subcommand("lens", "Steganographic lenses: design, simulate, example images");
  lens_cmd->require_subcommand(1);
  static LensArgs a;

  auto* design =
      lens_cmd->add_subcommand("design", "Design a source-optimised lens from a source/target pair");
  reads(design->add_option("--source", a.source, "Source image (PNG)")->required()->check(CLI::ExistingFile));
  reads(design->add_option("--target", a.target, "Target image (PNG)")->required()->check(CLI::ExistingFile));
  writes_folder(design->add_option("--out", a.out, "Output folder (replaced as a whole)")->required());
  add_setup_options(design, a);
  design->add_option("--seed", a.seed, "Annealing seed")->capture_default_str();
  design->add_option("--tile-px", a.design.matching.tile_px, "Matching tile pixels p (0: automatic)");
  design->add_option("--scales", a.design.matching.scales, "Patch scales tried in matching")
      ->capture_default_str();
  design->add_option("--keep", a.design.matching.keep, "FPTs kept per facet")->capture_default_str();
  design->add_option("--smoothing-weight", a.design.matching.smoothing_weight, "Weight of M_s (1: the spec)")
      ->capture_default_str();
  design
      ->add_option("--anneal-min-reduction", a.design.annealing.min_reduction,
                   "Annealing stops when a pass gains less than this x E_initial (spec: 0.1)")
      ->capture_default_str();
  design->add_option("--samples-per-facet", a.design.heights.samples_per_facet,
                     "Surface samples per facet side (0: microfacets)");
  design->add_flag("--no-anneal", a.no_anneal, "Skip simulated annealing");
  design->add_flag("--no-mesh", a.no_mesh, "Skip the STL/OBJ solid");
  design->add_flag("--fresnel", a.fresnel, "Fresnel losses in the simulated view");
  design
      ->add_option("--for", a.for_process, "print (2 % transition strips) or mill (V-bit reachable surface)")
      ->capture_default_str();
  design->add_option("--tool", a.tool, "Finishing V-bit of --for mill: vbit:<deg>:<tip flat mm>")
      ->capture_default_str();
  add_json_flag(design, a.json);
  design->callback([] { run_design(a); });

  auto* sim = lens_cmd->add_subcommand("simulate", "Simulate the view through a designed lens");
  reads(
      sim->add_option("--lens", a.lens, "lens.json")->required()->check(CLI::ExistingFile),
      [](const std::string& v) {
        return std::vector<std::string>{v, (std::filesystem::path(v).parent_path() / "report.json").string()};
      });
  reads(sim->add_option("--source", a.source, "Source image (PNG)")->required()->check(CLI::ExistingFile));
  writes(sim->add_option("--out", a.view_out, "View image to write (PNG)")->required());
  reads(sim->add_option("--target", a.target, "Target image: report PSNR and SSIM against it"))
      ->check(CLI::ExistingFile);
  // Given, a size must be one (a negative one was taken for "not given").
  sim->add_option("--width", a.width, "View width (px); default: the target's, or 8 N")
      ->check(CLI::Range(1, 16384));
  sim->add_option("--height", a.height, "View height (px); default: the target's, or 8 N")
      ->check(CLI::Range(1, 16384));
  sim->add_option("--supersample", a.supersample, "k x k rays per pixel (box filter)")->capture_default_str();
  sim->add_option("--pupil-samples", a.pupil_samples, "Rays per pixel over the pupil (blur)")
      ->capture_default_str();
  sim->add_option("--pupil-mm", a.pupil_mm, "Pupil diameter (mm)")->capture_default_str();
  sim->add_option("--seed", a.seed, "Pupil sampling seed")->capture_default_str();
  sim->add_flag("--fresnel", a.fresnel, "Fresnel losses");
  sim->add_option("--roughness-alpha", a.roughness_alpha, "GGX roughness of the top surface (0: smooth)")
      ->capture_default_str();
  sim->add_option("--rough-samples", a.rough_samples, "Microfacet samples per ray when rough")
      ->capture_default_str();
  add_json_flag(sim, a.json);
  sim->callback([] { run_simulate(a); });

  auto* ex = lens_cmd->add_subcommand("example", "Write the procedural example pair (random circles, panda)");
  writes(ex->add_option("--out", a.out, "Output folder")->required(), {"/circles.png", "/panda.png"});
  ex->add_option("--size", a.example_size, "Image size (px)")->capture_default_str();
  ex->add_option("--seed", a.seed, "Circle seed")->capture_default_str();
  ex->callback([] { run_example(a); });
}

}  // namespace
APPFAB_CLI_COMMAND(70, register_lens);
}  // namespace appfab::cli
