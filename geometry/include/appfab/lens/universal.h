// Universal steganographic lenses (spec §4.4, Fig. 4.8): a lens whose facets map injectively onto
// sub-regions of the source plane, and sources computed for it from targets (in-painting).
//
// Contract
//   Sub-regions (§4.4.1): the source plane is cut into N × N patches aligned with the facets
//   (facet_mm square, facet (i, j) over patch (i, j)), each patch into k × k square sub-regions of
//   side facet_mm / k (k = subdivisions), so sub-region (u, v) (u along x, v from the top) has its
//   centre at x = (u + 0.5)·facet_mm/k, y = lens_mm − (v + 0.5)·facet_mm/k. Only sub-regions that
//   lie wholly on the source image (setup.h's placement of a source_width_px × source_height_px
//   image) take part.
//   Dart throwing (§4.4.1): the facets are visited in a seeded random order; each takes one
//   sub-region at random (uniform) among those still unused, not touched by a reserved pixel of the
//   mask (a pixel > 0.5 whose square meets the sub-region), whose centre lies within ±search_fraction/2
//   of the source width of the facet centre in x and y (the window of matching.h) and that refraction
//   reaches from the facet centre at the base and at the maximum thickness (optics.h). The FPT is the
//   sub-region's centre with scale 1/k. No sub-region is used twice: the map is injective.
//   Lens (§4.4.3): orientation ⇄ height optimisation to convergence and the micro-facets (heights.h)
//   on those FPTs; the lens must fit max_thickness_mm (Error(kInvalidArgument) naming it and the
//   thickness needed).
//   In-painting (§4.4.2): the source is computed through the lens's own optics: the simulator's rays
//   (simulate.h: supersample² rays per pixel of a view the target's size, bilinear source lookups)
//   make the view a sparse linear function of the source, view = A·source; the pixels of used
//   sub-regions (not reserved) approach min ‖A·source − target‖² by SIRT (Gilbert 1972:
//   s ← s + C·Aᵀ·R·(t − A·s), R, C the inverse row and column sums), projected onto [0, 1] (printable)
//   after every step, for max_iterations or until the relative residual ‖t − A·s‖/‖t‖ is below
//   tolerance, started from the target seen through the affine map c = c_f + (q − q_f)·k. The other pixels
//   hold their values: reserved (masked) pixels the background (the question of Fig. 4.10; white, 1,
//   without one); unused sub-regions within camouflage_rings sub-regions (Chebyshev distance) of a
//   used one are then filled by texture synthesis (texture.h) from the in-painted pixels or an
//   exemplar; the rest keep the background. Micro-facets are planar, so one source pixel is seen
//   from up to k² places of its facet (k along each axis, (1 − 1/k) of a micro-facet apart): SIRT
//   settles on a compromise; the view reproduces the target when micro-facets are small against a
//   view pixel.
//   Errors: Error(kInvalidArgument) for bad options, a mask or background whose size is not the
//   source's (naming both sizes), a target smaller than N; Error(kNumerical) naming the facet when
//   dart throwing finds no free reachable sub-region for it.
#pragma once

#include <cstdint>
#include <vector>

#include "appfab/io/image.h"
#include "appfab/lens/heights.h"
#include "appfab/lens/matching.h"
#include "appfab/lens/surface.h"

namespace appfab::lens {

struct UniversalOptions {
  int subdivisions = 2;  // k: sub-regions per patch side (FPT scale 1/k)
  std::uint64_t seed = 1;
  HeightOptions heights;
  void validate() const;
};

struct UniversalMap {
  int facets = 0, subdivisions = 0;
  int regions_x = 0, regions_y = 0;  // sub-region grid (u, v) covering the source image
  int first_u = 0, first_v = 0;      // the grid's first whole sub-region
  std::vector<Fpt> fpts;             // per facet (j·N + i)
  std::vector<int> region;           // per facet: the sub-region index v·regions_x + u (grid-local)
  int fewest_candidates = 0;         // smallest choice a facet had when its dart landed
  double region_mm = 0;              // sub-region side
};

// §4.4.1. mask: empty, or source_width_px × source_height_px.
UniversalMap throw_darts(const LensSetup& setup, int source_width_px, int source_height_px,
                         const ImageF& mask, const UniversalOptions& options);

struct UniversalLens {
  UniversalMap map;
  LensSurface surface;
  std::vector<double> facet_heights_mm;
  std::vector<Vec3> facet_normals;
  HeightSummary heights;
};

// §4.4.1 + §4.4.3: the map and the lens built on it.
UniversalLens design_universal(const LensSetup& setup, int source_width_px, int source_height_px,
                               const ImageF& mask, const UniversalOptions& options);

struct InpaintOptions {
  int camouflage_rings = 1;  // sub-regions around used ones filled with texture (0: none)
  int texture_window_px = 7;
  int supersample = 2;      // rays per view pixel side, as the simulator's default
  int max_iterations = 50;  // SIRT iterations
  double tolerance = 1e-6;
  std::uint64_t seed = 1;
  void validate() const;
};

struct InpaintResult {
  ImageF source;              // source_width_px × source_height_px, gray
  std::vector<uint8_t> role;  // per pixel: 0 background, 1 in-painted, 2 reserved (mask), 3 camouflage
  int iterations = 0;         // SIRT iterations
  double relative_error = 0;  // its last relative residual ‖t − A·s‖ / ‖t‖
};

// §4.4.2. background, mask, exemplar: empty or (background, mask) the source's size; exemplar any
// size (empty: the in-painted pixels themselves are the texture).
InpaintResult inpaint_source(const UniversalLens& lens, int source_width_px, int source_height_px,
                             const ImageF& target, const ImageF& background, const ImageF& mask,
                             const ImageF& exemplar, const InpaintOptions& options);

// How many facets' patches cover each source pixel (the counts behind patch_heatmap, Fig. 4.7):
// histogram[c] = number of source pixels covered c times.
std::vector<long> coverage_histogram(const LensSetup& setup, int source_width_px, int source_height_px,
                                     const std::vector<Fpt>& chosen);

}  // namespace appfab::lens
