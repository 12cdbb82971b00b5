// The perceptual appearance distance F̃ of spec §3.10 (eq. 3.19, 3.20): the distance between a target
// measurement and a recipe's predicted appearance in CIELAB under one illuminant, CIEDE2000 on the
// diffuse reflectance ρ and integrated over the extrapolated scattering profiles.
//
// Contract
//   ColourSpace turns a vector of per-band values (one per band of the target, reflectance-like,
//   unitless, any sign) into CIELAB under one illuminant (to_lab), and measures a colour difference
//   (delta_e; CIEDE2000 in F̃). It is pluggable: colour_space() (perceptual/colour_space.h) builds the
//   one of §3.7.1 (5-band reflectance → spectrum → XYZ → Lab), tests may plug in another.
//   prepare_target(): the target side of F̃, prepared once.
//     - ρ̃: Lab of the measured ρ̄ per band (to_lab of the band vector).
//     - R̃_d(r): the target's profiles extrapolated by the unconstrained forward-model fit (spec §3.10:
//       the first mm of the measured profile is occluded by the device wall): per band the model's
//       profile R_d^QD(α̂, σ̂t, d; r) (eq. 3.1, 1/mm²) of the single-material fit of §3.5.2 (α̂, σ̂t free
//       per band, not tied to the pigments), lit as the measurement was (Measurement::
//       fibre_diameter_mm: the §3.4 fibre as a uniformly lit disk, or a pencil beam), sampled at
//       `samples` radii evenly spaced on [r0, r1] = [profile_r0_mm, profile_r1_mm] (r1 = 0: the
//       largest end of the target's fit ranges) with trapezoid weights w_i / (r1 − r0).
//     - The white level of the profile colours: every band's profile is scaled by one factor
//       k = 1 / max_{λ,i} R̃_d^λ(r_i), so the target's brightest band at its brightest radius is 1 and
//       its profile colours lie in [0, 1] like reflectances. A replica's profiles are scaled by
//       k M̃ / M, M = (1/bands) Σ_λ Σ_i w_i R_d^λ(r_i) its mean level over bands and radii (M̃ the
//       target's): as eq. 3.9 divides each profile by its mean μ, Ẽ compares the shape and the colour
//       of the profiles, not their absolute level (ρ's term carries that). One factor for all bands
//       keeps the bands' ratios, i.e. the colour. Lab at r_i is to_lab(k R̃(r_i)) for the target,
//       to_lab(k M̃/M R(r_i)) for the replica; a replica with M = 0 is black at every radius.
//   perceptual_distance(): for per-band reduced parameters (α, σt) of a replica (or a concentration
//   vector under a pigment set), eq. 3.19:
//       F̃ = w_r DE00(ρ, ρ̃)² + w_t Ẽ,   Ẽ = 1/(r1 − r0) ∫ DE00(R_d(r), R̃_d(r))² dr   (eq. 3.20)
//   with ρ from the ρ table (eq. 3.2) at the target's thickness and the integral as the trapezoid
//   rule above. PerceptualOptions carries w_r = 1 and w_t = 25 (the spec's w_t/w_r = 25).
//   perceptual_residuals(): the samples + 1 residuals whose squares sum to F̃ (what the recipe
//   optimiser minimises).
//   Errors: Error(kInvalidArgument) naming the option (negative or non-finite weight, both zero, a
//   bad range or sample count), or when the target's and the parameters' band counts differ;
//   Error(kNumerical) when the target's extrapolated profile has no positive mean.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"
#include "appfab/io/measurement.h"
#include "appfab/optics/qd.h"

namespace appfab::perceptual {

using Lab = std::array<double, 3>;  // L*, a*, b*

struct ColourSpace {
  std::string illuminant;  // its name, for reports ("planck:4700", "D65", "A")
  std::function<Lab(const std::vector<double>& band_values)> to_lab;
  std::function<double(const Lab&, const Lab&)> delta_e;  // CIEDE2000 for F̃
  // For pictures only (may be empty): display sRGB in [0, 1] (gamut-clipped, adapted to D65).
  std::function<std::array<double, 3>(const std::vector<double>& band_values)> to_srgb;
};

inline constexpr double kDefaultReflectanceWeight = 1.0;    // w_r of eq. 3.19
inline constexpr double kDefaultTranslucencyWeight = 25.0;  // w_t: §3.10, w_t / w_r = 25

struct PerceptualOptions {
  std::string illuminant = "planck:4700";  // §3.10: the lab's 4700 K halogen lamp
  double reflectance_weight = kDefaultReflectanceWeight;
  double translucency_weight = kDefaultTranslucencyWeight;
  double profile_r0_mm = 0.0;  // start of eq. 3.20's integral (the extrapolated, occluded part included)
  double profile_r1_mm = 0.0;  // its end; 0: the largest end of the target's fit ranges
  int samples = 48;            // radii of the trapezoid rule
  int max_iterations = 100;    // Levenberg–Marquardt iterations of the perceptual recipe
  // Error(kInvalidArgument) naming the field; the illuminant's name is checked by colour_space().
  void validate() const;
};

struct PerceptualTarget {
  std::string sample;
  double thickness_mm = 0.0;
  std::vector<double> band_centres_nm;
  std::vector<double> rho;                   // ρ̄ per band
  Lab rho_lab{};                             // ρ̃
  std::vector<double> r_mm, weight;          // radii on [r0, r1] and trapezoid weights / (r1 − r0)
  std::vector<std::vector<double>> profile;  // [band][radius] R̃_d, 1/mm² (extrapolated)
  std::vector<Lab> profile_lab;              // R̃_d(r_i) in Lab
  double white_scale_mm2 = 0.0;              // k, mm²
  double profile_mean_mm2 = 0.0;             // M̃, 1/mm²
  double source_radius_mm = 0.0;             // 0: pencil beam; else the fibre disk (Measurement)
  optics::detail::DiskQuadrature disk;       // of r_mm over that disk (empty for a pencil beam)
  std::vector<double> fit_albedo, fit_sigma_t_per_mm;  // the unconstrained fit, per band
  std::array<double, 2> range_mm{0, 0};                // [r0, r1]
};

struct PerceptualDistance {
  double total = 0.0;         // F̃ (eq. 3.19)
  double rho_delta_e = 0.0;   // DE00(ρ, ρ̃)
  double translucency = 0.0;  // Ẽ (eq. 3.20)
};

PerceptualTarget prepare_target(const fit::ForwardModel& model, const Measurement& target,
                                const fit::MaterialFit& target_fit, const ColourSpace& colour,
                                const PerceptualOptions& options);

// Residuals (target.r_mm.size() + 1) of F̃ for per-band reduced parameters (albedo, sigma_t, 1/mm);
// with d_albedo / d_sigma_t (each (r_mm.size() + 1) × bands, row-major) also their derivatives: ρ and
// R_d differentiated exactly (ceres::Jet), the colour space by central differences in the band values.
void perceptual_residuals(const fit::ForwardModel& model, const PerceptualTarget& target,
                          const ColourSpace& colour, const PerceptualOptions& options,
                          const std::vector<double>& albedo, const std::vector<double>& sigma_t_per_mm,
                          double* residuals, double* d_albedo = nullptr, double* d_sigma_t = nullptr);

PerceptualDistance perceptual_distance(const fit::ForwardModel& model, const PerceptualTarget& target,
                                       const ColourSpace& colour, const PerceptualOptions& options,
                                       const std::vector<double>& albedo,
                                       const std::vector<double>& sigma_t_per_mm);

// The same for a full concentration vector c (components order, base included) under `pigments`.
PerceptualDistance perceptual_distance(const fit::ForwardModel& model, const PerceptualTarget& target,
                                       const ColourSpace& colour, const PerceptualOptions& options,
                                       const fit::PigmentSet& pigments, const std::vector<double>& c);

}  // namespace appfab::perceptual
