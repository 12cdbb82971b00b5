// The source-optimised lens pipeline, spec §4.3 (Fig. 4.3), and the appfab.lens file.
#include "appfab/lens/design.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/lens/variants.h"

namespace appfab::lens {

void ThicknessOptions::validate() const {
  require(std::isfinite(min_base_mm) && min_base_mm > 0, "thickness min_base_mm", min_base_mm, "must be > 0");
  require(std::isfinite(min_search_fraction) && min_search_fraction > 0 && min_search_fraction <= 1,
          "thickness min_search_fraction", min_search_fraction, "must be in (0, 1]");
  require(std::isfinite(shrink) && shrink > 0 && shrink < 1, "thickness shrink", shrink, "must be in (0, 1)");
  require(max_attempts >= 1 && max_attempts <= 100, "thickness max_attempts", max_attempts,
          "must be in [1, 100]");
}

void DesignOptions::validate() const {
  thickness.validate();
  matching.validate();
  annealing.validate();
  heights.validate();
  simulate.validate();
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DesignResult design_lens(const LensSetup& setup, const ImageF& source, const ImageF& target,
                         const DesignOptions& options) {
  // The single view: the variant pipeline with one view (variants.h), which also meets the
  // thickness budget (thickness.h).
  LensView view;
  view.eye_dx_mm = setup.eye_dx_mm;
  view.eye_dy_mm = setup.eye_dy_mm;
  view.eye_mm = setup.eye_mm;
  VariantOptions vo;
  vo.design = options;
  return design_variant_lens(setup, {source}, {target}, {view}, vo).design;
}

DesignResult design_from_match(const LensSetup& setup, MatchResult match, const ImageF* source,
                               const DesignOptions& options, const std::vector<double>* start_heights_mm) {
  setup.validate();
  options.validate();
  const int n = setup.facets;
  const std::size_t nf = static_cast<std::size_t>(n) * n;
  require(match.facets == n && match.lists.size() == nf, "design_from_match: N² FPT lists needed");
  require(!start_heights_mm || start_heights_mm->size() == nf, "design_from_match: N² start heights needed");
  const Vec3 eye = eye_position(setup);
  DesignResult r;
  r.match = std::move(match);

  // 2. orientation of the best FPTs on the flat lens (§4.3.3), or at the heights of the previous
  // round of the outer loop (Fig. 4.3); drop unreachable FPTs.
  auto t0 = std::chrono::steady_clock::now();
  std::vector<double> heights =
      start_heights_mm ? *start_heights_mm : std::vector<double>(nf, setup.base_thickness_mm);
  std::vector<Vec3> normals(nf);
  std::vector<int> choice(nf, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    double xc, yc;
    facet_centre(setup, static_cast<int>(f % n), static_cast<int>(f / n), &xc, &yc);
    auto& list = r.match.lists[f];
    std::vector<Fpt> kept;
    for (const Fpt& fpt : list) {
      Vec3 nn;
      if (facet_normal(eye, Vec3(xc, yc, heights[f]), fpt.qx_mm, fpt.qy_mm, setup, &nn)) kept.push_back(fpt);
    }
    if (kept.empty())
      throw Error(ErrorCode::kNumerical,
                  "facet (" + std::to_string(f % n) + ", " + std::to_string(f / n) +
                      "): no matched patch can be reached by refraction (search_fraction = " +
                      std::to_string(setup.search_fraction) + ")");
    list = std::move(kept);
    facet_normal(eye, Vec3(xc, yc, heights[f]), list[0].qx_mm, list[0].qy_mm, setup, &normals[f]);
  }
  r.energy_before = total_energy(normals, n);

  // 3. simulated annealing (§4.3.4)
  if (options.anneal) {
    r.annealing = anneal(setup, r.match, heights, &choice, &normals, options.annealing);
  } else {
    r.annealing.energy_initial = r.annealing.energy_final = r.energy_before;
    r.annealing.termination = "disabled";
  }
  r.energy_after = total_energy(normals, n);
  r.seconds["annealing"] = seconds_since(t0);
  r.chosen.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) r.chosen[f] = r.match.lists[f][static_cast<std::size_t>(choice[f])];

  // 4. orientation ⇄ heights, then micro-facets (§4.3.5)
  t0 = std::chrono::steady_clock::now();
  r.heights = orient_and_integrate(setup, r.chosen, &heights, &normals, options.heights);
  r.surface = build_microfacet_surface(setup, r.chosen, heights, normals, options.heights);
  r.facet_heights_mm = heights;
  r.facet_normals = normals;
  r.seconds["heights"] = seconds_since(t0);
  // The thickness budget is checked by the caller (thickness.h), which may lower the base or
  // narrow the search window and design again.
  if (!source) return r;

  // 5. simulate the view (§4.2) and compare with the target
  t0 = std::chrono::steady_clock::now();
  SimulateOptions so = options.simulate;
  so.width_px = r.match.target.width;
  so.height_px = r.match.target.height;
  r.view = simulate_view(r.surface, *source, so).view;
  r.psnr_db = psnr_db(r.view, r.match.target);
  r.ssim = ssim(r.view, r.match.target);
  r.mosaic = patch_mosaic(setup, *source, r.chosen, r.match.tile_px);
  r.mosaic_psnr_db = psnr_db(r.mosaic, r.match.target);
  r.seconds["simulate"] = seconds_since(t0);
  return r;
}

namespace {
constexpr int kLensVersion = kLensFormatVersion;

nlohmann::json setup_json(const LensSetup& s) {
  return {{"lens_mm", s.lens_mm},
          {"facets", s.facets},
          {"microfacets", s.microfacets},
          {"ior", s.ior},
          {"source_gap_mm", s.source_gap_mm},
          {"eye_mm", s.eye_mm},
          {"eye_dx_mm", s.eye_dx_mm},
          {"eye_dy_mm", s.eye_dy_mm},
          {"base_thickness_mm", s.base_thickness_mm},
          {"max_thickness_mm", s.max_thickness_mm},
          {"source_width_mm", s.source_width_mm},
          {"source_dpi", s.source_dpi},
          {"search_fraction", s.search_fraction}};
}

}  // namespace

void write_lens_files(const std::string& dir, const LensSetup& setup, const std::vector<Fpt>& chosen,
                      const LensSurface& surface, const DesignResult* result,
                      const std::vector<LensView>* views, int channels) {
  require(channels == 1 || channels == 3, "write_lens_files: channels", channels, "must be 1 or 3");
  setup.validate();
  require(chosen.size() == static_cast<std::size_t>(setup.facets) * setup.facets,
          "write_lens_files: one FPT per facet needed");
  const std::filesystem::path d(dir);
  surface.write_exr((d / "surface.exr").string());
  write_heightmap_exr((d / "heightmap.exr").string(), surface.to_heightmap());
  nlohmann::json doc;
  doc["format"] = "appfab.lens";
  doc["version"] = kLensVersion;
  doc["setup"] = setup_json(setup);
  // Version 2: the views (§4.3.6) and the channel count.
  nlohmann::json vs = nlohmann::json::array();
  if (views) {
    for (const LensView& v : *views)
      vs.push_back({{"eye_dx_mm", v.eye_dx_mm},
                    {"eye_dy_mm", v.eye_dy_mm},
                    {"eye_mm", v.eye_mm},
                    {"rotation_deg", v.rotation_deg},
                    {"source", v.source},
                    {"target", v.target}});
  } else {
    vs.push_back({{"eye_dx_mm", setup.eye_dx_mm},
                  {"eye_dy_mm", setup.eye_dy_mm},
                  {"eye_mm", setup.eye_mm},
                  {"rotation_deg", 0},
                  {"source", 0},
                  {"target", 0}});
  }
  doc["views"] = vs;
  doc["channels"] = channels;
  doc["surface"] = "surface.exr";
  doc["heightmap"] = "heightmap.exr";
  doc["surface_grid"] = {{"samples_per_side", surface.samples},
                         {"samples_per_facet", surface.per_facet},
                         {"transition_fraction", surface.transition_fraction}};
  nlohmann::json fpts = nlohmann::json::array();
  for (const Fpt& f : chosen) fpts.push_back({f.qx_mm, f.qy_mm, f.scale, f.score});
  doc["fpts"] = {{"columns", {"qx_mm", "qy_mm", "scale", "score"}},
                 {"order", "facet (i, j) at j*facets + i"},
                 {"rows", fpts}};
  doc["summary"] = {{"thickness_mm_min", surface.min_z()}, {"thickness_mm_max", surface.max_z()}};
  if (result) {
    doc["summary"]["psnr_db"] = std::isfinite(result->psnr_db) ? result->psnr_db : 999.0;
    doc["summary"]["ssim"] = result->ssim;
    doc["summary"]["energy_before"] = result->energy_before;
    doc["summary"]["energy_after"] = result->energy_after;
  }
  write_file_atomic((d / "lens.json").string(), doc.dump(1) + "\n");
}

LensFile read_lens_json(const std::string& json_path) {
  const nlohmann::json j = read_json_file(json_path);
  const int version = check_header(j, json_path, "appfab.lens", kLensVersion);
  const JsonField doc(j, json_path);
  LensFile lf;
  const JsonField s = doc["setup"].object();
  lf.setup.lens_mm = s["lens_mm"].number();
  lf.setup.facets = s["facets"].int32();
  lf.setup.microfacets = s["microfacets"].int32();
  lf.setup.ior = s["ior"].number();
  lf.setup.source_gap_mm = s["source_gap_mm"].number();
  lf.setup.eye_mm = s["eye_mm"].number();
  if (version >= 2) {  // version 1: the eye above the lens centre
    lf.setup.eye_dx_mm = s["eye_dx_mm"].number();
    lf.setup.eye_dy_mm = s["eye_dy_mm"].number();
  }
  lf.setup.base_thickness_mm = s["base_thickness_mm"].number();
  lf.setup.max_thickness_mm = s["max_thickness_mm"].number();
  lf.setup.source_width_mm = s["source_width_mm"].number();
  lf.setup.source_dpi = s["source_dpi"].number();
  lf.setup.search_fraction = s["search_fraction"].number();
  try {
    lf.setup.validate();
  } catch (const Error& e) {
    s.fail(e.what());
  }
  if (version >= 2) {
    const JsonField vs = doc["views"].array();
    if (vs.size() == 0) vs.fail("must hold at least one view");
    if (vs.size() > 1024) vs.fail("has " + std::to_string(vs.size()) + " views, at most 1024");
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const JsonField v = vs[k].object();
      LensView w;
      w.eye_dx_mm = v["eye_dx_mm"].number();
      w.eye_dy_mm = v["eye_dy_mm"].number();
      w.eye_mm = v["eye_mm"].number();
      w.rotation_deg = v["rotation_deg"].int32();
      w.source = static_cast<int>(v["source"].integer(0, 1023));
      w.target = static_cast<int>(v["target"].integer(0, 1023));
      if (w.rotation_deg != 0 && w.rotation_deg != 90 && w.rotation_deg != 180 && w.rotation_deg != 270)
        v["rotation_deg"].fail(std::to_string(w.rotation_deg) + ": must be 0, 90, 180 or 270");
      try {
        view_setup(lf.setup, w).validate();
      } catch (const Error& e) {
        v.fail(e.what());
      }
      lf.views.push_back(w);
    }
    lf.channels = static_cast<int>(doc["channels"].integer(1, 3));
    if (lf.channels == 2) doc["channels"].fail("2: must be 1 (gray) or 3 (colour)");
  } else {
    LensView w;
    w.eye_mm = lf.setup.eye_mm;
    lf.views.push_back(w);
  }
  const JsonField rows = doc["fpts"]["rows"];
  if (rows.size() != static_cast<std::size_t>(lf.setup.facets) * lf.setup.facets)
    rows.fail("has " + std::to_string(rows.size()) +
              " rows, facets² = " + std::to_string(lf.setup.facets * lf.setup.facets));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto row = rows[k].numbers(4);
    lf.chosen.push_back({static_cast<float>(row[0]), static_cast<float>(row[1]), static_cast<float>(row[2]),
                         static_cast<float>(row[3])});
  }
  const auto base = std::filesystem::path(json_path).parent_path();
  lf.surface_path = (base / doc["surface"].text()).string();
  lf.heightmap_path = (base / doc["heightmap"].text()).string();
  lf.surface = LensSurface::read_exr(lf.setup, lf.surface_path);
  return lf;
}

ImageF patch_mosaic(const LensSetup& setup, const ImageF& source, const std::vector<Fpt>& chosen,
                    int tile_px) {
  const int n = setup.facets, p = tile_px;
  require(chosen.size() == static_cast<std::size_t>(n) * n && p >= 1,
          "patch_mosaic: N² FPTs and tile_px >= 1");
  const SourcePlacement place = place_source(setup, source.width, source.height);
  ImageF out(n * p, n * p, 1);
  const double d = setup.facet_mm();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Fpt& f = chosen[static_cast<std::size_t>(j) * n + i];
      // Tile pixel (c, r) sits (c + 0.5 − p/2)·d/p right of the facet centre; its patch point is
      // s times as far from the patch centre. The area filter matches the matching's resampling.
      const double pitch_px = d * f.scale / p / place.pitch_mm;
      const double x0 = place.col_of(f.qx_mm) + 0.5 - 0.5 * p * pitch_px;
      const double y0 = place.row_of(f.qy_mm) + 0.5 - 0.5 * p * pitch_px;
      const ImageF tile = resample_area(source, x0, y0, pitch_px, pitch_px, p, p, 0.0f);
      for (int r = 0; r < p; ++r)
        for (int c = 0; c < p; ++c) out.at(i * p + c, j * p + r) = tile.at(c, r);
    }
  return out;
}

ImageF render_shaded(const LensSurface& surface, int size_px) {
  require(size_px >= 1 && size_px <= 16384, "render size_px", size_px, "must be in [1, 16384]");
  ImageF img(size_px, size_px, 1);
  const Vec3 light = Vec3(-1, 1, 1.5).normalized();  // from the upper left
  const double lo = surface.min_z(), hi = surface.max_z(), span = std::max(hi - lo, 1e-9);
  const double L = surface.setup.lens_mm;
  for (int v = 0; v < size_px; ++v)
    for (int u = 0; u < size_px; ++u) {
      const double x = (u + 0.5) * L / size_px, y = L - (v + 0.5) * L / size_px;
      const double lambert = std::max(0.0, surface.normal_at(x, y).dot(light));
      const double height = (surface.height_at(x, y) - lo) / span;
      img.at(u, v) = static_cast<float>(std::clamp(0.75 * lambert + 0.25 * height, 0.0, 1.0));
    }
  return img;
}

std::vector<int> patch_coverage(const LensSetup& setup, int source_width_px, int source_height_px,
                                const std::vector<Fpt>& chosen) {
  const SourcePlacement place = place_source(setup, source_width_px, source_height_px);
  std::vector<int> count(static_cast<std::size_t>(source_width_px) * source_height_px, 0);
  const double half = 0.5 * setup.facet_mm();
  for (const Fpt& f : chosen) {
    const double h = half * f.scale;
    const int c0 = std::max(0, static_cast<int>(std::ceil(place.col_of(f.qx_mm - h))));
    const int c1 = std::min(source_width_px - 1, static_cast<int>(std::floor(place.col_of(f.qx_mm + h))));
    const int r0 = std::max(0, static_cast<int>(std::ceil(place.row_of(f.qy_mm + h))));
    const int r1 = std::min(source_height_px - 1, static_cast<int>(std::floor(place.row_of(f.qy_mm - h))));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) ++count[static_cast<std::size_t>(r) * source_width_px + c];
  }
  return count;
}

ImageF patch_heatmap(const LensSetup& setup, int source_width_px, int source_height_px,
                     const std::vector<Fpt>& chosen, int* max_count) {
  const std::vector<int> count = patch_coverage(setup, source_width_px, source_height_px, chosen);
  int mx = 0;
  for (int c : count) mx = std::max(mx, c);
  if (max_count) *max_count = mx;
  ImageF img(source_width_px, source_height_px, 3);
  for (std::size_t k = 0; k < count.size(); ++k) {
    const double t = mx > 0 ? static_cast<double>(count[k]) / mx : 0.0;
    // blue (0) → cyan → green → yellow → red (max), as Fig. 4.7: hue 240° → 0°, full saturation.
    const double hue = 4.0 * (1.0 - t);  // in units of 60°
    const double x = 1.0 - std::abs(std::fmod(hue, 2.0) - 1.0);
    double r = 0, g = 0, b = 0;
    if (hue < 1)
      r = 1, g = x;
    else if (hue < 2)
      r = x, g = 1;
    else if (hue < 3)
      g = 1, b = x;
    else
      g = x, b = 1;
    img.data[3 * k] = static_cast<float>(r);
    img.data[3 * k + 1] = static_cast<float>(g);
    img.data[3 * k + 2] = static_cast<float>(b);
  }
  return img;
}

}  // namespace appfab::lens
