// Shadow-edge previews (spec §3.7.3, "renders a synthetically fabricated recipe under step edge
// illumination to visualize the reflectance profile", as the photographs of Fig. 3.9): a slab of
// thickness d lit uniformly on one side of a straight edge and dark on the other, seen from above.
//
// Contract
//   Slab: thickness_mm (> 0 or +inf), eta, and per band its centre, reduced albedo α in (0, 1),
//   reduced extinction σ_t (1/mm) and diffuse reflectance ρ (the ρ table's inside-to-inside value,
//   optics/rho_table.h). slab_from_mix() takes them from a concentration vector (eq. 3.13, ρ from
//   eq. 3.2 through fit::ForwardModel::rho); slab_from_fit() from a measurement's fitted bands
//   (fit::MaterialFit: α, σ_t per band, ρ from the same table at the fit's thickness unless the
//   measured ρ̄ per band is given).
//   Edge response: the light falls on x < 0 (x across the edge, mm). The band's profile is the forward
//   model's R_d(r) (eq. 3.1, optics::qd_gaussians), a sum of 2-D Gaussians wᵢ e^{−r²/2vᵢ}/(2π vᵢ).
//   Integrated along the edge its line-spread function is Σ wᵢ e^{−x²/2vᵢ}/√(2π vᵢ); integrated over the
//   lit half-plane (the cumulative) the exitance at x is Σ wᵢ ½ erfc(x/√(2vᵢ)). Normalised by its
//   far-lit value Σ wᵢ this is the shape S(x) ∈ [0, 1] (S(−∞) = 1, S(0) = ½, S(+∞) = 0); the band value
//   at x is ρ · S(x): the lit side's ρ minus what leaks across the edge, the dark side what leaks onto
//   it. (The profile's level is the ρ table's, as in the forward model; QD only shapes it.)
//   Pixels: column i is at x = (i + ½ − W/2) · mm_per_px (the edge runs down the image centre, lit on
//   the left); every row is the same (the light is a straight edge). Band values → colour through
//   color::BandColorimeter (reconstruction → XYZ → sRGB, clipped colours reported: clipped_columns
//   and max_excess), RGB8 pixels (Image8, 3 channels). EdgeOptions::validate(): width_px and
//   height_px in [1, 4096], mm_per_px finite and > 0.
//   render_side_by_side(target, replica): both at the same scale, target on the left, replica on the
//   right, separated by gap_px columns of mid grey (128); each half is also returned alone.
//   write_png(path, image): through the project's PNG writer (io/png.h, atomic).
//   Errors: Error(kInvalidArgument) for bad options, a slab whose bands do not match the colorimeter,
//   or α/σ_t out of the profile's range (optics/qd.h message, naming the band).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "appfab/color/band_colorimeter.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"
#include "appfab/io/image.h"

namespace appfab::editor {

struct SlabBand {
  double centre_nm = 0.0;
  double albedo = 0.0, sigma_t_per_mm = 0.0;
  double rho = 0.0;
};

struct Slab {
  double thickness_mm = 0.0;
  double eta = 1.41;
  std::vector<SlabBand> bands;
  std::vector<double> rho() const;
};

Slab slab_from_mix(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                   const std::vector<double>& c, double thickness_mm);
Slab slab_from_fit(const fit::MaterialFit& fit, const fit::ForwardModel& model,
                   const std::optional<std::vector<double>>& measured_rho = std::nullopt);

// S(x) of one band (above).
double edge_shape(const SlabBand& band, double eta, double thickness_mm, double x_mm);

struct EdgeOptions {
  int width_px = 256, height_px = 256;
  double mm_per_px = 0.05;  // 256 px span 12.8 mm, a few diffusion lengths of the §3.9 silicones
  void validate() const;
};

struct EdgeImage {
  int width_px = 0, height_px = 0;
  double mm_per_px = 0.0;
  std::vector<double> x_mm;                      // per column
  std::vector<std::vector<double>> band_values;  // [column][band], ρ · S(x)
  int clipped_columns = 0;                       // columns whose sRGB colour was clipped
  double max_excess = 0.0;                       // largest linear-sRGB excess over [0, 1]
  Image8 rgb;                                    // width × height × 3, sRGB-encoded
};

EdgeImage render_shadow_edge(const Slab& slab, const color::BandColorimeter& colorimeter,
                             const EdgeOptions& options);

struct SideBySide {
  EdgeImage target, replica;
  int gap_px = 4;
  Image8 rgb;  // (2 W + gap) × H × 3
};

SideBySide render_side_by_side(const Slab& target, const Slab& replica,
                               const color::BandColorimeter& colorimeter, const EdgeOptions& options,
                               int gap_px = 4);

void write_png(const std::string& path, const Image8& rgb);

}  // namespace appfab::editor
