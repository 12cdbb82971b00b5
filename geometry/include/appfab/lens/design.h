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
//   The lens must fit the stock: max thickness ≤ setup.max_thickness_mm, else Error(kInvalidArgument)
//   naming max_thickness_mm and the thickness needed. Wall seconds per stage are in `seconds`.
//   write_lens_files(dir, …): <dir>/lens.json ("appfab.lens" version 1, docs/formats.md: the set-up,
//   the chosen FPTs, "surface": "surface.exr" — the exact samples, surface.h — and "heightmap":
//   "heightmap.exr" — the regular-grid resampling for CAM), surface.exr, heightmap.exr.
//   read_lens_json loads the set-up, FPTs and the exact surface. Errors: Error(kFormat) naming the
//   file and field.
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

struct DesignOptions {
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
};

DesignResult design_lens(const LensSetup& setup, const ImageF& source, const ImageF& target,
                         const DesignOptions& options);

struct LensFile {
  LensSetup setup;
  std::vector<Fpt> chosen;
  LensSurface surface;
  std::string surface_path, heightmap_path;  // resolved
};

void write_lens_files(const std::string& dir, const LensSetup& setup, const std::vector<Fpt>& chosen,
                      const LensSurface& surface, const DesignResult* result);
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
