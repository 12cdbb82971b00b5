// design_lens — the source-optimised lens pipeline (spec §4.3, Fig. 4.3) and its files.
//
// Contract
//   design_lens(setup, source, target): gray images in [0, 1] (to_gray of the PNGs).
//   1. facet–patch matching (matching.h); FPTs whose patch a facet cannot reach at the base
//      thickness are dropped (a facet with none left is an Error(kNumerical) naming it);
//   2. each facet takes its best FPT and is oriented (optics.h) on the flat lens;
//   3. simulated annealing (anneal.h) unless anneal = false; energy before/after in the result;
//   4. orientation ⇄ height alternation, then micro-facets (heights.h);
//   5. the view is simulated at the resampled target's size and compared (PSNR, SSIM); so is the
//      patch mosaic (the tiles filled with their patches, no optics).
//   The lens must fit the stock: max thickness ≤ setup.max_thickness_mm; by default the designer
//   meets it itself (ThicknessOptions below: a lower base, then a narrower search window; what it
//   gave up in `thickness`, the set-up used in `setup`), else Error(kInvalidArgument) naming
//   max_thickness_mm, the thickness needed and the smallest budget that works. design_lens is
//   design_variant_lens (variants.h) with one view. Wall seconds per stage are in `seconds`.
//   write_lens_files(dir, …): <dir>/lens.json ("appfab.lens" version 2, docs/formats.md: the set-up
//   with the eye's offset, the views (eye, source rotation, source and target index), the channels,
//   the chosen FPTs, "surface": "surface.exr" — the exact samples, surface.h — and "heightmap":
//   "heightmap.exr" — the regular-grid resampling for CAM), surface.exr, heightmap.exr.
//   read_lens_json loads the set-up, views, FPTs and the exact surface; it reads version 1 files
//   too (the eye above the lens centre, one view). Errors: Error(kFormat) naming the file and field.
//   render_shaded: the height field lit from the upper left (Lambert), gray, size × size.
//   patch_heatmap: Fig. 4.7 — over the source image, how many facets' patches cover each source
//   pixel, coloured blue (0) → red (max); the max is returned in *max_count.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "appfab/lens/anneal.h"
#include "appfab/lens/heights.h"
#include "appfab/lens/matching.h"
#include "appfab/lens/simulate.h"
#include "appfab/lens/surface.h"

namespace appfab::lens {

// The thickness budget (§4.5: the mill's 40 mm stock). With `automatic`, a design thicker than
// max_thickness_mm is made again, giving up first base thickness (lowered, down to min_base_mm:
// the same patches, steeper lenslets), then search window (search_fraction × shrink per step, down
// to min_search_fraction: flatter lenslets, fewer patches to choose from), at most max_attempts
// designs in all; what was given up is in DesignResult::thickness. When no attempt fits, or
// without `automatic`, Error(kInvalidArgument) names max_thickness_mm, the thickness needed, what
// was tried and the smallest max_thickness_mm that would work (the thinnest attempt).
// One view of a lens (variants.h, §4.3.6): an eye (setup.h's eye_dx_mm, eye_dy_mm, eye_mm), the
// source sources[source] turned counter-clockwise by rotation_deg, and the target it shows.
struct LensView {
  double eye_dx_mm = 0, eye_dy_mm = 0, eye_mm = 400.0;
  int rotation_deg = 0;
  int source = 0, target = 0;
};

struct ThicknessOptions {
  bool automatic = true;
  double min_base_mm = 5.0;  // a choice: a thinner slab bends and breaks when milled or handled
  double min_search_fraction = 0.04;
  double shrink = 0.8;
  int max_attempts = 12;
  void validate() const;
};

struct ThicknessSummary {
  int attempts = 0;                  // designs made (1: the first fitted)
  double needed_first_mm = 0;        // max thickness of the first attempt
  double base_thickness_mm = 0;      // the base used (setup's, or lowered)
  double search_fraction = 0;        // the search window used (setup's, or narrowed)
  std::vector<std::string> gave_up;  // e.g. "base_thickness_mm 20 -> 14.2"
};

struct DesignOptions {
  ThicknessOptions thickness;
  MatchingOptions matching;
  bool anneal = true;
  AnnealOptions annealing;
  HeightOptions heights;
  SimulateOptions simulate;  // width/height are set from the target
  void validate() const;
};

struct DesignResult {
  LensSurface surface;
  std::vector<Fpt> chosen;  // per facet, j·N + i
  std::vector<double> facet_heights_mm;
  std::vector<Vec3> facet_normals;
  MatchResult match;
  AnnealSummary annealing;
  HeightSummary heights;
  ImageF view;  // simulated
  double psnr_db = 0, ssim = 0;
  // The patch mosaic: each tile filled with its chosen FPT's source patch (no optics): the
  // quality the matching alone allows, for telling matching losses from surface losses.
  ImageF mosaic;
  double mosaic_psnr_db = 0;
  double energy_before = 0, energy_after = 0;  // eq. 4.3 summed, before/after annealing
  std::map<std::string, double> seconds;       // stage → wall seconds
  ThicknessSummary thickness;                  // the budget: what was given up to meet it
  LensSetup setup;                             // the set-up actually used (base, search window)
};

DesignResult design_lens(const LensSetup& setup, const ImageF& source, const ImageF& target,
                         const DesignOptions& options);

// Steps 2–4 (and 5 when `source` is given) on FPT lists already matched; the orientation starts at
// *start_heights_mm (the outer loop of Fig. 4.3) or on the flat lens. The thickness is not checked.
DesignResult design_from_match(const LensSetup& setup, MatchResult match, const ImageF* source,
                               const DesignOptions& options,
                               const std::vector<double>* start_heights_mm = nullptr);

struct LensFile {
  LensSetup setup;
  std::vector<LensView> views;  // version 1 files: the one view of the set-up's eye
  int channels = 1;             // 3: designed for colour images
  std::vector<Fpt> chosen;
  LensSurface surface;
  std::string surface_path, heightmap_path;  // resolved
};

// views: the lens's views (nullptr: the set-up's eye alone); channels: 1 gray, 3 colour.
void write_lens_files(const std::string& dir, const LensSetup& setup, const std::vector<Fpt>& chosen,
                      const LensSurface& surface, const DesignResult* result,
                      const std::vector<LensView>* views = nullptr, int channels = 1);
LensFile read_lens_json(const std::string& json_path);

// The patch mosaic at the resampled target's size (p = tile pixels per facet).
ImageF patch_mosaic(const LensSetup& setup, const ImageF& source, const std::vector<Fpt>& chosen,
                    int tile_px);

ImageF render_shaded(const LensSurface& surface, int size_px);
ImageF patch_heatmap(const LensSetup& setup, int source_width_px, int source_height_px,
                     const std::vector<Fpt>& chosen, int* max_count);
// The counts behind patch_heatmap: per source pixel (row-major), how many chosen patches (the
// facet's square scaled by its FPT scale around its centre) hold the pixel's centre.
std::vector<int> patch_coverage(const LensSetup& setup, int source_width_px, int source_height_px,
                                const std::vector<Fpt>& chosen);

}  // namespace appfab::lens
