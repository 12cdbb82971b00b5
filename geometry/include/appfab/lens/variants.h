// Variants of the source-optimised lens (spec §4.3.6): rotating lenses, several source → target
// pairings, multi-view lenses with master directions, colour images; and the thickness budget.
//
// Contract
//   A lens is designed for a list of views. View k is an eye (setup.h's frame: eye_dx_mm and
//   eye_dy_mm from the lens centre, eye_mm above the lens bottom), the source image
//   sources[source] turned by rotation_deg (0, 90, 180 or 270: the print turned counter-clockwise,
//   seen from above, about the lens centre, while lens and eye stay) and the target image
//   targets[target]. Images are all gray (1 channel) or all colour (3 channels), values in [0, 1];
//   all sources one size (square when some view turns it), all targets one size.
//   Matching (§4.3.2, §4.3.6): views with the same eye see every facet's patch at the same source
//   point, so their scores are summed (match_pairs: a rotation is one more pair, a colour image
//   three, one per channel). Views with different eyes (multi-view): each eye in turn is the
//   master; its best candidates_per_master FPTs orient the facet (on the flat lens, later at the
//   facet's height) and every other eye's ray through the facet centre is traced to the source,
//   where that eye's tiles are scored (M_d of eq. 4.1, the patch at the traced point, same scale);
//   an FPT scores the sum over all views, and per facet the best `keep` over all masters are kept
//   (within accept_mse·|P| per pair of the best). The FPTs are stored for the reference eye
//   (views[0]'s): the source point its ray reaches through the master-oriented facet, so that
//   orientation, annealing and heights (design.h) run unchanged.
//   Outer loop (Fig. 4.3): with several eyes, the FPTs are scored again at the facets' heights
//   (heights move the points the eyes reach) and the lens is made again from those heights, while
//   the mean PSNR over the views rises, at most outer_iterations rounds.
//   The thickness budget: DesignOptions::thickness (design.h).
//   Each view is simulated at the matched target's size (N·p square, options.design.simulate) and
//   compared with its target: PSNR over all channels, SSIM the mean of the channels' SSIM.
//   Errors: Error(kInvalidArgument) naming the view, source or target: no view, an index out of
//   range, a target that no view shows, a rotation not in {0, 90, 180, 270}, a rotated source that
//   is not square, sizes or channel counts that differ, an eye not above the lens
//   (eye_mm ≤ max_thickness_mm); the thickness budget's error (design.h).
#pragma once

#include <vector>

#include "appfab/lens/design.h"

namespace appfab::lens {

struct VariantOptions {
  DesignOptions design;
  int outer_iterations = 3;       // rounds of the Fig. 4.3 loop (several eyes only)
  int candidates_per_master = 0;  // 0: max(4, keep / eyes)
  void validate() const;
};

struct ViewResult {
  LensView view;
  ImageF image, target;  // simulated view and the target as matched (N·p square)
  double psnr_db = 0, ssim = 0, lost_fraction = 0;
};

struct VariantResult {
  DesignResult design;  // the lens; view/psnr_db/ssim/mosaic are view 0's
  std::vector<ViewResult> views;
  std::vector<double> round_mean_psnr_db;  // mean PSNR over the views after each outer round
  int rounds_kept = 1;                     // the round whose lens was kept (1-based)
};

VariantResult design_variant_lens(const LensSetup& setup, const std::vector<ImageF>& sources,
                                  const std::vector<ImageF>& targets, const std::vector<LensView>& views,
                                  const VariantOptions& options);

// The set-up seen from view v (its eye).
LensSetup view_setup(const LensSetup& setup, const LensView& v);

// The source turned counter-clockwise by rotation_deg ∈ {0, 90, 180, 270} (seen from above: row 0
// at the largest y); any channel count. Error(kInvalidArgument) for another angle or a non-square
// image turned by 90 or 270.
ImageF rotate_source(const ImageF& image, int rotation_deg);

// Fig. 4.14's circular-cross layout: nine eyes at the set-up's eye height, the centre one above
// (eye_dx_mm, eye_dy_mm), four on the inner cone (apex inner_cone_deg at the lens centre) along ±x
// and ±y, four on the cone of twice the apex along the diagonals; all showing `target`.
std::vector<LensView> circular_cross_views(const LensSetup& setup, double inner_cone_deg, int target = 0);

// What view v shows through the surface (source unturned: the view turns it), gray or colour.
SimulateResult simulate_lens_view(const LensSurface& surface, const LensView& v, const ImageF& source,
                                  const SimulateOptions& options);

// PSNR over every channel; SSIM the mean of the channels' (simulate.h's for one channel).
double image_psnr_db(const ImageF& a, const ImageF& b);
double image_ssim(const ImageF& a, const ImageF& b);

// One channel of an image, and an image made of channel planes.
ImageF channel_plane(const ImageF& image, int channel);
ImageF merge_planes(const std::vector<ImageF>& planes);

}  // namespace appfab::lens
