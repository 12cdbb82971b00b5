// appfab lens design|simulate|example — steganographic lenses (spec ch. 4).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>

#include "appfab/cam/tool.h"
#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/heightmap.h"
#include "appfab/io/png.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "appfab/lens/mill_mode.h"
#include "appfab/lens/variants.h"
#include "appfab/mesh/solid.h"
#include "cli.h"
#include "numbers.h"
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
  // Variants (§4.3.6), colour and the thickness budget.
  std::vector<std::string> sources, targets, view_eyes, rotations;
  std::string eye, layout, views_out;
  double cone_deg = 1.15;
  bool color = false, fixed_thickness = false;
  int outer_iterations = 3;
  // Mill-aware design (mill_mode.h): --for mill --tool vbit:<deg>:<tip mm>.
  std::string for_process = "print", tool = "vbit:30:0.1";
  // Rough-surface view (rough.h, App. B Fig. B.2).
  double roughness_alpha = 0;
  int rough_samples = 16;
};

ImageF load_gray(const std::string& path) { return to_gray(read_png(path)); }

// A PNG as RGB (gray replicated, alpha dropped) for colour lenses.
ImageF load_rgb(const std::string& path) {
  const ImageF in = read_png(path);
  if (in.channels == 3) return in;
  ImageF out(in.width, in.height, 3);
  for (int y = 0; y < in.height; ++y)
    for (int x = 0; x < in.width; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = in.at(x, y, in.channels >= 3 ? c : 0);
  return out;
}

ImageF load_image(const std::string& path, bool color) { return color ? load_rgb(path) : load_gray(path); }

// An eye "X,Y,Z" in the lens frame (mm) as the set-up's offset from the lens centre and height.
lens::LensView parse_eye(const std::string& text, const std::string& option, const lens::LensSetup& s) {
  const std::vector<double> v = parse_numbers(text, option, 3);
  lens::LensView e;
  e.eye_dx_mm = v[0] - 0.5 * s.lens_mm;
  e.eye_dy_mm = v[1] - 0.5 * s.lens_mm;
  e.eye_mm = v[2];
  return e;
}

// The views of a design: eyes (--view, --views cross9, or the set-up's eye) × sources × rotations,
// in that order; one target for all of them, or one target per view.
std::vector<lens::LensView> build_views(const LensArgs& a) {
  std::vector<lens::LensView> eyes;
  if (!a.layout.empty()) {
    if (a.layout != "cross9")
      throw Error(ErrorCode::kInvalidArgument,
                  "--views = '" + a.layout + "': unknown layout (known: cross9)");
    eyes = lens::circular_cross_views(a.setup, a.cone_deg);
  }
  for (const std::string& v : a.view_eyes) eyes.push_back(parse_eye(v, "--view", a.setup));
  if (eyes.empty()) {
    lens::LensView e;
    e.eye_dx_mm = a.setup.eye_dx_mm;
    e.eye_dy_mm = a.setup.eye_dy_mm;
    e.eye_mm = a.setup.eye_mm;
    eyes.push_back(e);
  }
  std::vector<int> rot = {0};
  if (!a.rotations.empty()) {
    rot.clear();
    for (const std::string& r : a.rotations) {
      const double d = parse_number(r, "--rotations");
      if (d != 0 && d != 90 && d != 180 && d != 270)
        throw Error(ErrorCode::kInvalidArgument, "--rotations = " + r + ": must be 0, 90, 180 or 270");
      rot.push_back(static_cast<int>(d));
    }
  }
  std::vector<lens::LensView> views;
  for (const lens::LensView& e : eyes)
    for (std::size_t s = 0; s < a.sources.size(); ++s)
      for (int r : rot) {
        lens::LensView v = e;
        v.source = static_cast<int>(s);
        v.rotation_deg = r;
        v.target = a.targets.size() == 1 ? 0 : static_cast<int>(views.size());
        views.push_back(v);
      }
  if (a.targets.size() != 1 && a.targets.size() != views.size())
    throw Error(ErrorCode::kInvalidArgument,
                "--target: " + std::to_string(a.targets.size()) + " targets for " +
                    std::to_string(views.size()) + " views (" + std::to_string(eyes.size()) + " eyes x " +
                    std::to_string(a.sources.size()) + " sources x " + std::to_string(rot.size()) +
                    " rotations): give one target, or one per view");
  return views;
}

nlohmann::json view_json(const lens::LensView& v, const lens::LensSetup& s) {
  return {{"eye_mm", {0.5 * s.lens_mm + v.eye_dx_mm, 0.5 * s.lens_mm + v.eye_dy_mm, v.eye_mm}},
          {"rotation_deg", v.rotation_deg},
          {"source", v.source},
          {"target", v.target}};
}

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

void run_design(LensArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.material.empty()) a.setup.ior = lens::ior_preset(a.material);
  a.design.anneal = !a.no_anneal;
  a.design.annealing.seed = a.seed;
  a.design.simulate.fresnel = a.fresnel;
  a.design.thickness.automatic = !a.fixed_thickness;
  if (!a.eye.empty()) {
    const lens::LensView e = parse_eye(a.eye, "--eye", a.setup);
    a.setup.eye_dx_mm = e.eye_dx_mm;
    a.setup.eye_dy_mm = e.eye_dy_mm;
    a.setup.eye_mm = e.eye_mm;
  }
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
  const std::vector<lens::LensView> views = build_views(a);
  std::vector<ImageF> sources, targets;
  for (const std::string& f : a.sources) sources.push_back(load_image(f, a.color));
  for (const std::string& f : a.targets) targets.push_back(load_image(f, a.color));
  const ImageF& source = sources[0];
  // The result folder is built beside --out and renamed into place once complete (outputs.h): a
  // failed or killed run leaves no lens.json without its report.json.
  StagedFolder result(a.out, "--out", "lens.json");
  const std::filesystem::path dir(result.path());

  lens::VariantOptions vo;
  vo.design = a.design;
  vo.outer_iterations = a.outer_iterations;
  lens::VariantResult vr = lens::design_variant_lens(a.setup, sources, targets, views, vo);
  lens::DesignResult& r = vr.design;
  nlohmann::json mill_doc;
  if (a.for_process == "mill") {
    const auto tm = std::chrono::steady_clock::now();
    lens::MillSummary ms;
    const double psnr_print = r.psnr_db, ssim_print = r.ssim;
    r.surface = lens::mill_surface(r.surface, mill, &ms);
    // Every view seen again through the surface the V-bit can cut.
    for (lens::ViewResult& v : vr.views) {
      lens::SimulateOptions so = a.design.simulate;
      so.width_px = v.target.width;
      so.height_px = v.target.height;
      const lens::SimulateResult sim =
          lens::simulate_lens_view(r.surface, v.view, sources[static_cast<std::size_t>(v.view.source)], so);
      v.image = sim.view;
      v.lost_fraction = sim.lost_fraction;
      v.psnr_db = lens::image_psnr_db(v.image, v.target);
      v.ssim = lens::image_ssim(v.image, v.target);
    }
    r.view = vr.views[0].image;
    r.psnr_db = vr.views[0].psnr_db;
    r.ssim = vr.views[0].ssim;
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
  lens::write_lens_files(dir.string(), r.setup, r.chosen, surf, &r, &views, sources[0].channels);
  write_heightmap_png((dir / "heightmap.png").string(), surf.to_heightmap());
  write_png((dir / "view.png").string(), r.view);
  write_png((dir / "target.png").string(), vr.views[0].target);
  // Every further view (§4.3.6): view_<k>.png and target_<k>.png.
  nlohmann::json views_doc = nlohmann::json::array();
  for (std::size_t k = 0; k < vr.views.size(); ++k) {
    nlohmann::json v = view_json(vr.views[k].view, r.setup);
    v["psnr_db"] = finite_or(vr.views[k].psnr_db, 999.0);
    v["ssim"] = vr.views[k].ssim;
    v["lost_fraction"] = vr.views[k].lost_fraction;
    if (k > 0) {
      v["image"] = "view_" + std::to_string(k) + ".png";
      write_png((dir / ("view_" + std::to_string(k) + ".png")).string(), vr.views[k].image);
      write_png((dir / ("target_" + std::to_string(k) + ".png")).string(), vr.views[k].target);
    }
    views_doc.push_back(v);
  }
  write_png((dir / "mosaic.png").string(), r.mosaic);
  int max_overlap = 0;
  write_png((dir / "heatmap.png").string(),
            lens::patch_heatmap(r.setup, source.width, source.height, r.chosen, &max_overlap));
  write_png((dir / "surface.png").string(),
            lens::render_shaded(r.surface, std::min(1024, 4 * r.surface.samples)));
  r.seconds["outputs"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_out).count() -
                         (r.seconds.count("mesh") ? r.seconds["mesh"] : 0.0);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {
      {"format", "appfab.lens_report"},
      {"version", 2},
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
  // Version 2: the views, the outer loop, the thickness budget, the channels.
  report["views"] = views_doc;
  report["channels"] = sources[0].channels;
  report["outer_loop"] = {{"mean_psnr_db", vr.round_mean_psnr_db}, {"round_kept", vr.rounds_kept}};
  report["thickness_budget"] = {{"automatic", a.design.thickness.automatic},
                                {"attempts", r.thickness.attempts},
                                {"needed_first_mm", r.thickness.needed_first_mm},
                                {"max_thickness_mm", r.setup.max_thickness_mm},
                                {"base_thickness_mm", r.thickness.base_thickness_mm},
                                {"search_fraction", r.thickness.search_fraction},
                                {"gave_up", r.thickness.gave_up}};
  if (!mill_doc.is_null()) report["mill"] = mill_doc;
  write_file_atomic((dir / "report.json").string(), report.dump(2) + "\n");
  result.commit();
  if (a.json) {
    print_json(report);
  } else {
    std::cout << "lens: " << a.setup.facets << "x" << a.setup.facets << " facets, " << a.setup.microfacets
              << "x" << a.setup.microfacets << " micro-facets; PSNR " << report["psnr_db"].get<double>()
              << " dB, SSIM " << r.ssim << "; thickness " << r.surface.min_z() << ".." << r.surface.max_z()
              << " mm; energy " << r.energy_before << " -> " << r.energy_after << "; " << total << " s\n";
    for (std::size_t k = 1; k < vr.views.size(); ++k)
      std::cout << "view " << k << ": PSNR " << finite_or(vr.views[k].psnr_db, 999.0) << " dB, SSIM "
                << vr.views[k].ssim << "\n";
    for (const std::string& g : r.thickness.gave_up)
      std::cout << "thickness budget (max " << r.setup.max_thickness_mm << " mm): gave up " << g << "\n";
    std::cout << "written: " << a.out << "\n";
  }
}

void run_simulate(LensArgs& a) {
  require_complete_lens(a.lens);
  lens::LensFile lf = lens::read_lens_json(a.lens);
  const bool color = lf.channels == 3;
  if (!a.eye.empty()) {  // one view, from another eye (view 0's source and rotation)
    const lens::LensView e = parse_eye(a.eye, "--eye", lf.setup);
    lens::LensView v = lf.views[0];
    v.eye_dx_mm = e.eye_dx_mm;
    v.eye_dy_mm = e.eye_dy_mm;
    v.eye_mm = e.eye_mm;
    try {
      lens::view_setup(lf.setup, v).validate();
    } catch (const Error& err) {
      throw Error(ErrorCode::kInvalidArgument, "--eye = '" + a.eye + "': " + err.what());
    }
    lf.views = {v};
  }
  int n_sources = 0, n_targets = 0;
  for (const lens::LensView& v : lf.views) {
    n_sources = std::max(n_sources, v.source + 1);
    n_targets = std::max(n_targets, v.target + 1);
  }
  if (static_cast<int>(a.sources.size()) != n_sources)
    throw Error(ErrorCode::kInvalidArgument, "--source: the lens '" + a.lens + "' has views of " +
                                                 std::to_string(n_sources) + " source(s), " +
                                                 std::to_string(a.sources.size()) + " given");
  if (!a.targets.empty() && static_cast<int>(a.targets.size()) != n_targets)
    throw Error(ErrorCode::kInvalidArgument, "--target: the lens '" + a.lens + "' shows " +
                                                 std::to_string(n_targets) + " target(s), " +
                                                 std::to_string(a.targets.size()) + " given");
  std::vector<ImageF> sources, targets;
  for (const std::string& f : a.sources) sources.push_back(load_image(f, color));
  for (const std::string& f : a.targets) targets.push_back(load_image(f, color));
  lens::SimulateOptions so;
  so.fresnel = a.fresnel;
  so.pupil_samples = a.pupil_samples;
  so.supersample = a.supersample;
  so.pupil_mm = a.pupil_mm;
  so.seed = a.seed;
  so.roughness_alpha = a.roughness_alpha;
  so.rough_samples = a.rough_samples;
  so.width_px = a.width > 0 ? a.width : (!targets.empty() ? targets[0].width : 8 * lf.setup.facets);
  so.height_px = a.height > 0 ? a.height : (!targets.empty() ? targets[0].height : 8 * lf.setup.facets);
  std::unique_ptr<StagedFolder> views_dir;
  if (!a.views_out.empty())
    views_dir = std::make_unique<StagedFolder>(a.views_out, "--views-out", "views.json");
  nlohmann::json doc, views_doc = nlohmann::json::array();
  for (std::size_t k = 0; k < lf.views.size(); ++k) {
    const lens::LensView& v = lf.views[k];
    const lens::SimulateResult r =
        lens::simulate_lens_view(lf.surface, v, sources[static_cast<std::size_t>(v.source)], so);
    nlohmann::json vd = view_json(v, lf.setup);
    vd["lost_fraction"] = r.lost_fraction;
    if (!targets.empty()) {
      ImageF target = targets[static_cast<std::size_t>(v.target)];
      if (target.width != so.width_px || target.height != so.height_px) {
        std::vector<ImageF> planes;
        for (int c = 0; c < target.channels; ++c)
          planes.push_back(lens::resample_area(
              lens::channel_plane(target, c), 0, 0, static_cast<double>(target.width) / so.width_px,
              static_cast<double>(target.height) / so.height_px, so.width_px, so.height_px));
        target = lens::merge_planes(planes);
      }
      vd["psnr_db"] = finite_or(lens::image_psnr_db(r.view, target), 999.0);
      vd["ssim"] = lens::image_ssim(r.view, target);
    }
    if (k == 0) {
      write_png(a.view_out, r.view);
      doc = {{"view", a.view_out},
             {"width_px", so.width_px},
             {"height_px", so.height_px},
             {"lost_fraction", r.lost_fraction}};
      if (vd.contains("psnr_db")) {
        doc["psnr_db"] = vd["psnr_db"];
        doc["ssim"] = vd["ssim"];
      }
    }
    if (views_dir) {
      const std::string name = "view_" + std::to_string(k) + ".png";
      write_png((std::filesystem::path(views_dir->path()) / name).string(), r.view);
      vd["image"] = name;
    }
    views_doc.push_back(vd);
  }
  doc["views"] = views_doc;
  if (views_dir) {
    write_file_atomic((std::filesystem::path(views_dir->path()) / "views.json").string(),
                      nlohmann::json({{"lens", a.lens}, {"views", views_doc}}).dump(2) + "\n");
    views_dir->commit();
  }
  if (a.json) {
    print_json(doc);
  } else {
    std::cout << "view: " << a.view_out;
    if (doc.contains("psnr_db")) std::cout << "; PSNR " << doc["psnr_db"] << " dB, SSIM " << doc["ssim"];
    std::cout << "\n";
    for (std::size_t k = 1; k < views_doc.size(); ++k) {
      std::cout << "view " << k;
      if (views_doc[k].contains("psnr_db"))
        std::cout << ": PSNR " << views_doc[k]["psnr_db"] << " dB, SSIM " << views_doc[k]["ssim"];
      std::cout << "\n";
    }
  }
}

void run_example(LensArgs& a) {
  require(a.example_size >= 8 && a.example_size <= lens::kMaxExampleSizePx, "--size", a.example_size,
          "must be in [8, 8192] pixels");
  make_directories(a.out, "--out");
  const std::filesystem::path dir(a.out);
  if (a.color) {
    // Colour examples: three independent layers of circles as R, G, B; the panda tinted (R = panda,
    // G = 0.8 panda, B = 1 - 0.6 panda: a warm panda on a blue ground).
    const int n = a.example_size, c = 4 * a.example_size;
    write_png((dir / "circles.png").string(),
              lens::merge_planes({lens::random_circles(n, c, a.seed), lens::random_circles(n, c, a.seed + 1),
                                  lens::random_circles(n, c, a.seed + 2)}));
    const ImageF p = lens::picture(n);
    ImageF g = p, b = p;
    for (std::size_t k = 0; k < p.data.size(); ++k) {
      g.data[k] = 0.8f * p.data[k];
      b.data[k] = 1.0f - 0.6f * p.data[k];
    }
    write_png((dir / "panda.png").string(), lens::merge_planes({p, g, b}));
  } else {
    write_png((dir / "circles.png").string(),
              lens::random_circles(a.example_size, 4 * a.example_size, a.seed));
    write_png((dir / "panda.png").string(), lens::picture(a.example_size));
  }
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
  reads(design->add_option("--source", a.sources, "Source image (PNG); repeat for several pairings (§4.3.6)")
            ->required()
            ->check(CLI::ExistingFile));
  reads(design
            ->add_option("--target", a.targets,
                         "Target image (PNG); one, or one per view (eye x source x rotation)")
            ->required()
            ->check(CLI::ExistingFile));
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
  // Variants (§4.3.6), colour and the thickness budget.
  design
      ->add_option("--eye", a.eye,
                   "Eye position X,Y,Z in the lens frame (mm); default: above the centre at --eye-mm")
      ->excludes(design->get_option("--eye-mm"));
  design->add_option("--view", a.view_eyes,
                     "A further eye X,Y,Z (mm) of a multi-view lens; repeat (replaces --eye)");
  design->add_option("--views", a.layout, "Eye layout: cross9 (Fig. 4.14: nine eyes on a circular cross)");
  design->add_option("--cone-deg", a.cone_deg, "cross9: apex of the inner viewing cone (degrees)")
      ->capture_default_str();
  design
      ->add_option("--rotations", a.rotations,
                   "Source turned by these angles (0,90,180,270), one target each")
      ->delimiter(',');
  design->add_flag("--color", a.color, "Colour images: match summed over R, G, B; RGB views");
  design
      ->add_option("--outer-iterations", a.outer_iterations,
                   "Rounds of re-matching after heights (several eyes)")
      ->capture_default_str();
  design->add_flag("--fixed-thickness", a.fixed_thickness,
                   "Do not lower the base or narrow the search window to meet --max-thickness-mm");
  design->add_option("--min-base-mm", a.design.thickness.min_base_mm, "Thickness budget: lowest base (mm)")
      ->capture_default_str();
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
  reads(sim->add_option("--source", a.sources, "Source image (PNG); one per source of the lens")
            ->required()
            ->check(CLI::ExistingFile));
  writes(sim->add_option("--out", a.view_out, "View image to write (PNG)")->required());
  reads(sim->add_option("--target", a.targets, "Target image(s), one per target of the lens: PSNR and SSIM"))
      ->check(CLI::ExistingFile);
  writes_folder(sim->add_option("--views-out", a.views_out,
                                "Folder for every view's image (view_<k>.png, views.json)"));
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
  sim->add_option("--eye", a.eye,
                  "See view 0 from this eye X,Y,Z (mm, lens frame) instead of the lens's views");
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
  ex->add_flag("--color", a.color, "Colour images (RGB circles, a tinted panda)");
  ex->callback([] { run_example(a); });
}

}  // namespace
APPFAB_CLI_COMMAND(70, register_lens);
}  // namespace appfab::cli
