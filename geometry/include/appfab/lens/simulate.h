// The forward model (spec §4.2): the image a pinhole eye sees through the lens, and image quality.
//
// Contract
//   The view is registered to the lens: view pixel (u, v) of a width × height view covers the lens
//   point x = (u + 0.5)·L/width, y = L − (v + 0.5)·L/height (row 0 at the largest y, like the target).
//   For each pixel the ray from the eye to the surface point above (x, y) (occlusion by other parts
//   of the surface is not modelled) refracts by the triangle's normal (optics.h), crosses the slab,
//   leaves the flat bottom and lands on the source plane, where the gray source is looked up
//   bilinearly (placement: setup.h; outside the source, and rays lost by total internal reflection
//   or through a side, give 0). With `fresnel` the value is scaled by both interfaces'
//   transmittance. Each pixel averages supersample² rays spread evenly over its footprint on the
//   lens (a box filter: the eye integrates over the pixel, so thin features such as the transition
//   between facets count by their area, not by whether a pixel centre hits them). pupil_samples > 1 averages
//   rays from that many points of a pupil disk of diameter pupil_mm around the eye (stratified, seeded), all
//   through the same surface point (the eye focused on the lens): blur from the lenslets' depth. Threads
//   split rows; the result does not depend on the thread count. psnr_db: 10·log10(1/MSE) for values in [0, 1]
//   (+inf for identical images). ssim: mean SSIM (Wang et al. 2004: 11×11 Gaussian window σ = 1.5, K1 = 0.01,
//   K2 = 0.03, L = 1) over the pixels whose window lies inside the image. Both need two gray images of the
//   same size. Errors: Error(kInvalidArgument) for bad options, empty or mismatched images.
#pragma once

#include <cstdint>

#include "appfab/io/image.h"
#include "appfab/lens/surface.h"

namespace appfab::lens {

struct SimulateOptions {
  int width_px = 256, height_px = 256;
  bool fresnel = false;
  int supersample = 2;  // k × k rays per pixel over its footprint (box filter)
  int pupil_samples = 1;
  double pupil_mm = 4.0;
  std::uint64_t seed = 1;
  int threads = 0;
  // Rough top surface (App. B Fig. B.2; rough.h): GGX roughness α_g (0: smooth, the specular
  // refraction above) and microfacet samples per ray; each sample refracts through a GGX normal drawn
  // around the triangle's normal and carries the eq. 41 weight (seeded per row: thread-independent);
  // lost samples (total internal reflection, a side) contribute 0 and are not in lost_fraction.
  double roughness_alpha = 0.0;
  int rough_samples = 16;
  void validate() const;
};

struct SimulateResult {
  ImageF view;
  double lost_fraction = 0;  // rays lost (TIR, sides)
};

SimulateResult simulate_view(const LensSurface& surface, const ImageF& source,
                             const SimulateOptions& options);

double psnr_db(const ImageF& a, const ImageF& b);
double ssim(const ImageF& a, const ImageF& b);

}  // namespace appfab::lens
