// appfab.lens.design (spec ch. 4) and appfab.cam.plan (§4.5) with their options structs as keyword
// arguments (geometry/lens/design.h, geometry/cam/toolpath.h). Both release the GIL.
#include "appfab/cam/machine.h"
#include "appfab/cam/post.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/tool.h"
#include "appfab/cam/toolpath.h"
#include "appfab/lens/design.h"
#include "bindings.h"

namespace appfab::python {
namespace {

ImageF image_of(const py::handle& h, const char* what) {
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 2)
    throw Error(ErrorCode::kInvalidArgument,
                std::string(what) + ": expected a 2-D gray image (rows, columns)");
  ImageF img(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), 1);
  std::copy(a.data(), a.data() + a.size(), img.data.begin());
  return img;
}

py::array_t<float> array_of(ImageF&& img) {
  auto* heap = new std::vector<float>(std::move(img.data));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>({img.height, img.width}, heap->data(), owner);
}

struct LensArgs {
  lens::LensSetup setup;
  lens::DesignOptions design;
};

Kwargs<LensArgs> lens_kwargs() {
  Kwargs<LensArgs> k;
#define APPFAB_SETUP(name) \
  k.field(#name, [](LensArgs& a, py::handle h) { a.setup.name = h.cast<decltype(a.setup.name)>(); })
#define APPFAB_DESIGN(key, path) \
  k.field(key, [](LensArgs& a, py::handle h) { a.design.path = h.cast<decltype(a.design.path)>(); })
  APPFAB_SETUP(lens_mm);
  APPFAB_SETUP(facets);
  APPFAB_SETUP(microfacets);
  APPFAB_SETUP(ior);
  APPFAB_SETUP(source_gap_mm);
  APPFAB_SETUP(eye_mm);
  APPFAB_SETUP(base_thickness_mm);
  APPFAB_SETUP(max_thickness_mm);
  APPFAB_SETUP(source_width_mm);
  APPFAB_SETUP(source_dpi);
  APPFAB_SETUP(search_fraction);
  APPFAB_DESIGN("anneal", anneal);
  APPFAB_DESIGN("tile_px", matching.tile_px);
  APPFAB_DESIGN("scales", matching.scales);
  APPFAB_DESIGN("smoothing_weight", matching.smoothing_weight);
  APPFAB_DESIGN("keep", matching.keep);
  APPFAB_DESIGN("accept_mse", matching.accept_mse);
  APPFAB_DESIGN("threads", matching.threads);
  APPFAB_DESIGN("seed", annealing.seed);
  APPFAB_DESIGN("swaps_per_facet", annealing.swaps_per_facet);
  APPFAB_DESIGN("max_passes", annealing.max_passes);
  APPFAB_DESIGN("patience", annealing.patience);
  APPFAB_DESIGN("min_reduction", annealing.min_reduction);
  APPFAB_DESIGN("height_iterations", heights.max_iterations);
  APPFAB_DESIGN("height_tolerance_mm", heights.tolerance_mm);
  APPFAB_DESIGN("micro_iterations", heights.micro_iterations);
  APPFAB_DESIGN("samples_per_facet", heights.samples_per_facet);
  APPFAB_DESIGN("fresnel", simulate.fresnel);
#undef APPFAB_SETUP
#undef APPFAB_DESIGN
  return k;
}

py::dict design_py(py::handle source, py::handle target, const py::kwargs& kw) {
  LensArgs a;
  lens_kwargs().apply("lens.design", kw, a);
  a.setup.validate();
  a.design.validate();
  const ImageF s = image_of(source, "source"), t = image_of(target, "target");
  lens::DesignResult r;
  HeightMap map;
  {
    py::gil_scoped_release release;
    r = lens::design_lens(a.setup, s, t, a.design);
    map = r.surface.to_heightmap();
  }
  py::dict d;
  d["psnr_db"] = r.psnr_db;
  d["ssim"] = r.ssim;
  d["mosaic_psnr_db"] = r.mosaic_psnr_db;
  d["energy_before"] = r.energy_before;
  d["energy_after"] = r.energy_after;
  d["thickness_mm_min"] = r.surface.min_z();
  d["thickness_mm_max"] = r.surface.max_z();
  d["max_slope_deg"] = r.surface.max_slope_deg();
  d["facet_heights_mm"] = r.facet_heights_mm;
  d["view"] = array_of(std::move(r.view));
  d["mosaic"] = array_of(std::move(r.mosaic));
  d["pixel_mm"] = map.pixel_mm;
  d["origin_mm"] = py::make_tuple(map.origin_x_mm, map.origin_y_mm);
  ImageF h(map.nx, map.ny, 1);
  h.data = std::move(map.z_mm);
  d["heightmap_mm"] = array_of(std::move(h));  // rows = y from origin_y_mm upwards (io/heightmap.h)
  d["seconds"] = r.seconds;
  return d;
}

struct PlanArgs {
  cam::PlanOptions o;
  std::string machine = cam::kDefaultMachine, tool = cam::kDefaultFinishingTool, rough_tool, origin, raster,
              format;
};

py::dict plan_py(py::object heightmap_mm, py::object pixel_mm, py::object lens, py::object out,
                 const py::kwargs& kw) {
  PlanArgs a;
  Kwargs<PlanArgs> k;
  k.member("machine", &PlanArgs::machine)
      .member("tool", &PlanArgs::tool)
      .member("rough_tool", &PlanArgs::rough_tool)
      .member("origin", &PlanArgs::origin)
      .member("raster", &PlanArgs::raster)
      .member("format", &PlanArgs::format)
      .field("stock_mm",
             [](PlanArgs& p, py::handle h) {
               const auto v = h.cast<std::vector<double>>();
               if (v.size() != 3)
                 throw Error(ErrorCode::kInvalidArgument, "cam.plan: stock_mm: expected (x, y, z)");
               p.o.stock.x_mm = v[0], p.o.stock.y_mm = v[1], p.o.stock.z_mm = v[2];
             })
      .field("clamp_margin_mm",
             [](PlanArgs& p, py::handle h) { p.o.stock.clamp_margin_mm = h.cast<double>(); })
      .field("safe_clearance_mm",
             [](PlanArgs& p, py::handle h) { p.o.stock.safe_clearance_mm = h.cast<double>(); });
#define APPFAB_PLAN(name) \
  k.field(#name, [](PlanArgs& p, py::handle h) { p.o.name = h.cast<decltype(p.o.name)>(); })
  APPFAB_PLAN(job);
  APPFAB_PLAN(stepover_mm);
  APPFAB_PLAN(rough_stepover_mm);
  APPFAB_PLAN(stepdown_mm);
  APPFAB_PLAN(allowance_mm);
  APPFAB_PLAN(chord_tol_mm);
  APPFAB_PLAN(reach_tol_mm);
  APPFAB_PLAN(max_dip_mm);
  APPFAB_PLAN(cusp_fill);
#undef APPFAB_PLAN
  k.apply("cam.plan", kw, a);
  HeightMap map;
  std::string input = "(numpy)";
  if (!lens.is_none()) {
    if (!heightmap_mm.is_none())
      throw Error(ErrorCode::kInvalidArgument, "cam.plan: give lens or heightmap_mm, not both");
    const cam::Surface s = cam::load_surface(lens.cast<std::string>());
    map = s.map;
    input = s.source;
  } else {
    if (heightmap_mm.is_none() || pixel_mm.is_none())
      throw Error(ErrorCode::kInvalidArgument,
                  "cam.plan: give lens='lens.json' or heightmap_mm with pixel_mm");
    const ImageF img = image_of(heightmap_mm, "heightmap_mm");
    map = HeightMap(img.width, img.height, pixel_mm.cast<double>());
    map.z_mm = img.data;
    map.validate();
  }
  const cam::Machine machine = cam::load_machine(a.machine);
  a.o.tool = cam::parse_tool(a.tool);
  if (!a.rough_tool.empty()) {
    a.o.rough = true;
    a.o.rough_tool = cam::parse_tool(a.rough_tool);
  }
  if (!a.raster.empty()) a.o.raster = cam::parse_raster(a.raster);
  if (!a.origin.empty()) a.o.origin = cam::parse_origin(a.origin);
  const cam::Language lang = cam::output_language(machine, a.format, "cam.plan: format");
  a.o.output_step_mm = cam::output_step_mm(lang);
  const std::string out_path = out.is_none() ? std::string() : out.cast<std::string>();
  cam::Plan plan;
  {
    py::gil_scoped_release release;
    plan = cam::plan_toolpath(map, machine, a.o);
    if (!out_path.empty()) cam::write_plan(plan, out_path, lang);
  }
  nlohmann::json doc = cam::summary_json(plan);
  doc["input"] = input;
  if (!out_path.empty()) doc["toolpath"] = out_path;
  return to_python(doc);
}

}  // namespace

void bind_geometry(py::module_& m) {
  py::module_ lens = m.def_submodule("lens", "Steganographic lenses (spec ch. 4)");
  lens.def(
      "design", &design_py, py::arg("source"), py::arg("target"),
      "Design a lens (lens/design.h) from 2-D gray images in [0, 1]. Keywords: LensSetup (lens_mm, facets,\n"
      "microfacets, ior, source_gap_mm, eye_mm, base_thickness_mm, max_thickness_mm, source_width_mm,\n"
      "source_dpi, search_fraction) and DesignOptions (anneal, seed, tile_px, scales, smoothing_weight,\n"
      "keep, accept_mse, threads, swaps_per_facet, max_passes, patience, min_reduction,\n"
      "height_iterations, height_tolerance_mm, micro_iterations, samples_per_facet, fresnel).");
  py::module_ cam = m.def_submodule("cam", "Toolpaths for the mill (spec §4.5)");
  cam.def(
      "plan", &plan_py, py::kw_only(), py::arg("heightmap_mm") = py::none(), py::arg("pixel_mm") = py::none(),
      py::arg("lens") = py::none(), py::arg("out") = py::none(),
      "Plan the toolpath (cam/toolpath.h) for a height map (2-D array, mm; rows = y upwards) or a "
      "lens.json,\n"
      "as `appfab cam plan`; returns the appfab.cam_summary; out= writes the toolpath and <out>.json.\n"
      "Keywords: machine, tool, rough_tool, stock_mm=(x, y, z), origin, raster, format, clamp_margin_mm,\n"
      "safe_clearance_mm and PlanOptions (job, stepover_mm, rough_stepover_mm, stepdown_mm,\n"
      "allowance_mm, chord_tol_mm, reach_tol_mm, max_dip_mm, cusp_fill).");
}

}  // namespace appfab::python
