// appfab cam plan|verify — toolpaths for the 3-axis mill (Roland EGX-600 RML-1, ISO G-code) from a
// lens surface, an STL or a height map, and an independent verifier of the result.
#include <filesystem>
#include <iostream>
#include <sstream>

#include "appfab/cam/machine.h"
#include "appfab/cam/post.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/core/error.h"
#include "appfab/io/heightmap.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

std::vector<double> parse_triple(const std::string& s, const std::string& name) {
  return parse_numbers(s, name + " (X,Y,Z in mm)", 3);
}

std::string lens_json_path(const std::string& lens) {
  return std::filesystem::is_directory(lens) ? (std::filesystem::path(lens) / "lens.json").string() : lens;
}

// A design input: a lens folder or lens.json (only a complete `lens design` result), .stl or .exr.
std::string design_path(const std::string& value) {
  const std::string path = lens_json_path(value);
  if (std::filesystem::path(path).extension() == ".json") require_complete_lens(path);
  return path;
}

// The files a design option stands for (outputs.h).
std::vector<std::string> design_files(const std::string& value) {
  const std::string path = lens_json_path(value);
  if (std::filesystem::path(path).extension() != ".json") return {path};
  return {path, (std::filesystem::path(path).parent_path() / "report.json").string()};
}

// Flags bind straight into the library's options (cam::PlanOptions, cam::VerifyOptions), so every
// default lives in one header; only what needs parsing (tool specs, X,Y,Z, names) is text here.
struct PlanArgs {
  cam::PlanOptions o;
  std::string lens, stl, heightmap, machine = cam::kDefaultMachine, tool = cam::kDefaultFinishingTool,
                                    rough_tool, stock, origin = cam::origin_name(o.origin), format, out,
                                    raster = cam::raster_name(o.raster);
  double stl_pixel_mm = cam::kDefaultSurfacePixelMm;
  bool json = false;
};

struct VerifyArgs {
  cam::VerifyOptions o;
  std::string toolpath, machine = cam::kDefaultMachine, tool, rough_tool, against, png;
  double stl_pixel_mm = cam::kDefaultSurfacePixelMm;
  bool json = false;
};

void run_plan(PlanArgs& a) {
  const int inputs = !a.lens.empty() + !a.stl.empty() + !a.heightmap.empty();
  if (inputs != 1) usage_error("cam plan: give exactly one of --lens, --stl, --heightmap");
  const std::string input = !a.lens.empty() ? design_path(a.lens) : !a.stl.empty() ? a.stl : a.heightmap;
  const cam::Surface surface = cam::load_surface(input, a.stl_pixel_mm, a.stl_pixel_mm);
  const cam::Machine machine = cam::load_machine(a.machine);
  cam::PlanOptions& o = a.o;
  o.tool = cam::parse_tool(a.tool);
  if (!a.rough_tool.empty()) {
    o.rough = true;
    o.rough_tool = cam::parse_tool(a.rough_tool);
  }
  o.raster = cam::parse_raster(a.raster);
  const auto s = parse_triple(a.stock, "--stock-mm");
  o.stock.x_mm = s[0], o.stock.y_mm = s[1], o.stock.z_mm = s[2];
  o.origin = cam::parse_origin(a.origin);
  const cam::Language lang = cam::output_language(machine, a.format, "--format");
  o.output_step_mm = cam::output_step_mm(lang);
  const cam::Plan plan = cam::plan_toolpath(surface.map, machine, o);
  cam::write_plan(plan, a.out, lang);
  auto doc = cam::summary_json(plan);
  doc["toolpath"] = a.out;
  doc["input"] = surface.source;
  if (a.json) {
    print_json(doc);
  } else {
    const auto& sm = plan.summary;
    std::cout << "wrote " << a.out << " (" << (lang == cam::Language::kRml1 ? "RML-1" : "G-code") << ") and "
              << a.out << ".json\n"
              << "toolpoints " << sm.toolpoints << ", estimated " << sm.estimated_minutes << " min, scallop "
              << sm.scallop_mm << " mm, max gouge " << sm.max_gouge_mm << " mm\n";
  }
}

void run_verify(const VerifyArgs& a) {
  const cam::Surface design = cam::load_surface(design_path(a.against), a.stl_pixel_mm, a.stl_pixel_mm);
  const cam::Machine machine = cam::load_machine(a.machine);
  std::vector<std::string> tools;
  if (!a.rough_tool.empty()) tools.push_back(a.rough_tool);
  tools.push_back(a.tool);
  const auto rep = cam::verify_toolpath(a.toolpath, machine, tools, design.map, a.o);
  const std::string png = a.png.empty() ? a.toolpath + ".verify.png" : a.png;
  cam::write_verify_png(png, rep);
  std::vector<std::string> messages;
  for (const auto& v : rep.violations) messages.push_back(v.message);
  nlohmann::json doc = {
      {"format", "appfab.cam_verify"},
      {"version", 1},
      {"toolpath", a.toolpath},
      {"against", design.source},
      {"ok", rep.ok()},
      {"moves", rep.moves},
      {"cutting_moves", rep.cutting_moves},
      {"max_deviation_mm", rep.deviation.mm},
      {"max_deviation_at_mm", {rep.deviation.x_mm, rep.deviation.y_mm}},
      {"max_gouge_at_mm", {rep.gouge.x_mm, rep.gouge.y_mm}},
      {"rms_deviation_mm", rep.rms_deviation_mm},
      {"max_gouge_mm", rep.gouge.mm},
      {"reachable_deviation_mm", rep.reachable_deviation.mm},
      {"reachable_deviation_at_mm", {rep.reachable_deviation.x_mm, rep.reachable_deviation.y_mm}},
      {"unreached_mm", rep.unreached.mm},
      {"unreached_at_mm", {rep.unreached.x_mm, rep.unreached.y_mm}},
      {"unreached_area_mm2", rep.unreached_area_mm2},
      {"max_feed_mm_per_s", rep.max_feed_mm_per_s},
      {"max_spindle_rpm", rep.max_spindle_rpm},
      {"violation_count", rep.violation_count},
      {"violations", messages},
      {"png", png}};
  if (a.json) {
    print_json(doc);
  } else {
    std::cout << (rep.ok() ? "OK" : "FAILED") << ": " << rep.moves << " moves; machined - design: max "
              << rep.deviation.mm << " mm, rms " << rep.rms_deviation_mm << " mm, deepest gouge "
              << rep.gouge.mm << " mm; above the reachable surface: max " << rep.reachable_deviation.mm
              << " mm; narrower than the tool: " << rep.unreached_area_mm2 << " mm2, up to "
              << rep.unreached.mm << " mm at (" << rep.unreached.x_mm << ", " << rep.unreached.y_mm
              << "); picture " << png << "\n";
    for (const auto& v : messages) std::cout << "  violation: " << v << "\n";
  }
  if (!rep.ok())
    throw Error(ErrorCode::kInvalidArgument, "verify: " + std::to_string(rep.violation_count) +
                                                 " limit(s) broken in '" + a.toolpath + "'");
}

void register_cam(CLI::App& app, Globals&) {
  auto* cam = app.add_subcommand("cam", "Toolpaths for the 3-axis mill (RML-1, G-code) and their verifier");
  cam->require_subcommand(1);

  static PlanArgs p;
  auto* plan = cam->add_subcommand("plan", "Plan roughing + finishing toolpaths from a surface");
  reads(plan->add_option("--lens", p.lens, "Lens directory (or its lens.json)"), design_files);
  reads(plan->add_option("--stl", p.stl, "Closed STL mesh (its top surface is machined)"));
  reads(plan->add_option("--heightmap", p.heightmap, "EXR height map"));
  plan->add_option("--machine", p.machine, "roland-egx600 | generic-gcode")->capture_default_str();
  plan->add_option("--tool", p.tool, "Finishing tool: vbit:<deg>:<tip mm>[:<dia mm>] | ball:<mm> | flat:<mm>")
      ->capture_default_str();
  plan->add_option("--rough-tool", p.rough_tool, "Roughing flat end mill, flat:<mm> (default: no roughing)");
  plan->add_option("--stepover-mm", p.o.stepover_mm, "Finishing step-over (mm)")->capture_default_str();
  plan->add_option("--stock-mm", p.stock, "Stock block X,Y,Z (mm)")->required();
  plan->add_option("--origin", p.origin, "model | stock-corner | stock-centre")->capture_default_str();
  plan->add_option("--format", p.format, "rml | gcode (default: the machine's language)");
  writes(
      plan->add_option("--out", p.out, "Toolpath file to write (its summary goes to <out>.json)")->required(),
      {".json"});
  plan->add_option("--raster", p.raster, "Finishing raster direction: x | y | both")->capture_default_str();
  plan->add_flag_callback(
      "--no-cusp-fill", [] { p.o.cusp_fill = false; },
      "No extra finishing segments where the raster leaves more than the scallop above the "
      "reachable surface");
  plan->add_option("--stepdown-mm", p.o.stepdown_mm, "Roughing layer depth (mm)")->capture_default_str();
  plan->add_option("--allowance-mm", p.o.allowance_mm, "Roughing stock allowance (mm)")
      ->capture_default_str();
  plan->add_option("--clamp-margin-mm", p.o.stock.clamp_margin_mm,
                   "Band along the stock sides kept free for clamps (mm)")
      ->capture_default_str();
  plan->add_option("--safe-clearance-mm", p.o.stock.safe_clearance_mm, "Safe Z above the stock top (mm)")
      ->capture_default_str();
  plan->add_option("--chord-tol-mm", p.o.chord_tol_mm, "Collinear-point simplification tolerance (mm)")
      ->capture_default_str();
  plan->add_option("--reach-tol-mm", p.o.reach_tol_mm,
                   "Material the tool may leave where it cannot reach (mm)")
      ->capture_default_str();
  plan->add_option("--stl-pixel-mm", p.stl_pixel_mm,
                   "Height-map pixel when rasterising an STL or resampling a lens (mm)")
      ->capture_default_str();
  plan->add_option("--job", p.o.job, "Job name for the header")->capture_default_str();
  add_json_flag(plan, p.json);
  plan->callback([] { run_plan(p); });

  static std::string ts_kind = "mesa", ts_out;
  static double ts_size = 10, ts_pixel = 0.05;
  auto* ts =
      cam->add_subcommand("testsurface", "Write a synthetic design surface (EXR height map + PNG preview)");
  ts->add_option("--kind", ts_kind, "flat | mesa (70-degree walls) | dome")->capture_default_str();
  ts->add_option("--size-mm", ts_size, "Side of the square surface (mm)")->capture_default_str();
  ts->add_option("--pixel-mm", ts_pixel, "Sample spacing (mm)")->capture_default_str();
  writes(ts->add_option("--out", ts_out, "EXR file to write")->required(), {".png"});
  ts->callback([] {
    const HeightMap m = cam::test_surface(ts_kind, ts_size, ts_pixel);
    write_heightmap_exr(ts_out, m);
    write_heightmap_png(ts_out + ".png", m);
    std::cout << "wrote " << ts_out << " (" << m.nx << " x " << m.ny << " samples, " << ts_pixel
              << " mm) and " << ts_out << ".png\n";
  });

  static std::string cr_from, cr_out;
  static std::vector<double> cr_window;
  static double cr_pixel = 0.05;
  auto* cr = cam->add_subcommand(
      "crop",
      "Write a window of a design (lens.json, .exr, .stl) as an EXR height map: a test piece to cut first");
  reads(cr->add_option("--from", cr_from, "Design: lens directory or lens.json, .stl or .exr")->required(),
        design_files);
  cr->add_option("--window-mm", cr_window, "x0,y0,x1,y1 in the design's frame (mm)")
      ->required()
      ->delimiter(',')
      ->expected(4);
  cr->add_option("--stl-pixel-mm", cr_pixel,
                 "Height-map pixel when rasterising an STL or resampling a lens (mm)")
      ->capture_default_str();
  writes(cr->add_option("--out", cr_out, "EXR file to write")->required(), {".png"});
  cr->callback([] {
    const cam::Surface s = cam::load_surface(design_path(cr_from), cr_pixel, cr_pixel);
    const HeightMap m = cam::crop_surface(s.map, cr_window[0], cr_window[1], cr_window[2], cr_window[3]);
    write_heightmap_exr(cr_out, m);
    write_heightmap_png(cr_out + ".png", m);
    std::cout << "wrote " << cr_out << " (" << m.nx << " x " << m.ny << " samples, " << m.pixel_mm
              << " mm, x " << m.origin_x_mm << " to " << m.origin_x_mm + m.width_mm() << " mm, y "
              << m.origin_y_mm << " to " << m.origin_y_mm + m.height_mm() << " mm) and " << cr_out
              << ".png\n";
  });

  static VerifyArgs v;
  auto* ver = cam->add_subcommand(
      "verify", "Simulate a toolpath and check it against the design; exit 1 when a limit is broken");
  reads(ver->add_option("--toolpath", v.toolpath, "RML-1 or G-code file")->required(),
        [](const std::string& t) {
          return std::vector<std::string>{t, t + ".json"};
        });
  ver->add_option("--machine", v.machine, "roland-egx600 | generic-gcode")->capture_default_str();
  ver->add_option("--tool", v.tool,
                  "The tool in the file: vbit:<deg>:<tip mm>[:<dia mm>] | ball:<mm> | flat:<mm>")
      ->required();
  ver->add_option("--rough-tool", v.rough_tool,
                  "The roughing tool, when the file starts with a roughing operation");
  reads(ver->add_option("--against", v.against, "Design: lens directory or lens.json, .stl or .exr")
            ->required(),
        design_files);
  ver->add_option("--gouge-tol-mm", v.o.gouge_tol_mm, "Largest allowed gouge below the design (mm)")
      ->capture_default_str();
  ver->add_option("--stl-pixel-mm", v.stl_pixel_mm,
                  "Height-map pixel when rasterising an STL or resampling a lens (mm)")
      ->capture_default_str();
  writes(ver->add_option("--png", v.png,
                         "Shaded picture of the simulated surface (default <toolpath>.verify.png)"));
  add_json_flag(ver, v.json);
  ver->callback([] { run_verify(v); });
}

}  // namespace
APPFAB_CLI_COMMAND(80, register_cam);
}  // namespace appfab::cli
