// Scene export for physically based renderers (Mitsuba 3, pbrt-v4): a fitted material, or a recipe's
// predicted material, as a homogeneous participating medium inside a dielectric slab, lit as the §3.4
// instrument lights it. docs/export.md states the units and the band -> spectrum / RGB rule.
//
// Contract
//   SceneMaterial holds, per band (centre_nm ascending, > 0), the spec's REDUCED scattering and
//   absorption coefficients sigma_s_per_mm, sigma_a_per_mm (>= 0, sigma_t = sigma_s + sigma_a > 0;
//   §3.3: the materials are modelled as isotropic scatterers with reduced parameters, so the medium is
//   written with an isotropic phase function, g = 0, which keeps sigma'_s = (1 - g) sigma_s by the
//   similarity relation), the relative index eta in (1, 3] of the boundary (the sample in air) and the
//   slab thickness_mm (> 0, or +infinity: written as a slab of optical thickness
//   kSemiInfiniteOpticalThickness at the smallest sigma_t).
//   material_from_fit(m, fit): the measurement's fitted alpha, sigma_t per band (fit/single.h) with its
//   eta and thickness. material_from_recipe(r, p, eta): the pigment mix of eq. 3.13 per band
//   (fit/pigments.h) at the recipe's thickness.
//   ExportOptions: scene_unit_mm (> 0; lengths in the scene are mm / scene_unit_mm and coefficients
//   per scene unit are per-mm values * scene_unit_mm: 1 = millimetres, 1000 = metres), colour
//   (spectrum: piecewise-linear spectra at the band centres; rgb: the band values interpolated
//   linearly in wavelength at kRgbWavelengthsNm), lighting (reflectance45: a collimated beam at 45 deg
//   incidence over the whole slab, the LED illumination of eq. 3.6; beam: a spot of
//   beam_radius_mm at normal incidence, the §3.4 contact fibre of the profile), slab_mm (> 0, the side
//   of the square slab), view_mm (> 0, the side of the square the camera looks at, straight down),
//   width_px/height_px in [1, 16384], samples_per_pixel in [1, 2^20], max_depth in [1, 2^20].
//   validate() throws Error(kInvalidArgument) naming the field. The writers return the scene text
//   (mitsuba3_xml: a <scene version="3.0.0"> document; pbrt_v4_scene: a pbrt-v4 scene file);
//   Error(kInvalidArgument) naming the band and field for a material out of range.
//   A SceneMesh (vertices in mm, triangles wound counter-clockwise seen from outside, indices in
//   range; validate()) replaces the slab: it is placed with the top centre of its bounding box at the
//   origin, where the slab's top face is, so the camera and lights see it as they see the slab.
//   Mitsuba 3 reads meshes from files: mitsuba3_xml references `mesh_file` (written beside the scene
//   by the caller with ply_binary: binary little-endian PLY, float32 vertices in scene units, the
//   placement applied); pbrt-v4 gets the mesh inline ("trianglemesh").
//   Mitsuba 3 rejects RGB components above 1 for sigma_t, so sigma_t is written normalised
//   (sigma_t / max sigma_t) with scale = max sigma_t * scene_unit_mm, in both colour modes; albedo is
//   sigma_s / sigma_t. pbrt-v4 takes sigma_a, sigma_s directly (per scene unit) with scale 1.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"
#include "appfab/io/measurement.h"
#include "appfab/recipe/recipe.h"

namespace appfab::scene {

// A semi-infinite sample is written as a slab this many mean free paths thick at its smallest sigma_t:
// sigma_tr d = 1000 sqrt(3 (1 - alpha)) diffusion lengths: 173 at albedo 0.99, 17 at 0.9999, and the
// diffuse light reaching the bottom falls as e^(-sigma_tr d) (below 4e-8 at 0.9999).
inline constexpr double kSemiInfiniteOpticalThickness = 1000.0;
// Spectra are written from kSpectrumMinNm to kSpectrumMaxNm (CIE 1931's 360-830 nm): the end bands'
// values are repeated at these ends, so every renderer holds them constant outside the bands
// instead of applying its own rule (zero, or clamping).
inline constexpr double kSpectrumMinNm = 360.0, kSpectrumMaxNm = 830.0;
// The wavelengths sampled for RGB: near the dominant wavelengths of the sRGB primaries.
inline constexpr std::array<double, 3> kRgbWavelengthsNm = {610.0, 550.0, 465.0};

struct MediumBand {
  double centre_nm = 0;
  double sigma_s_per_mm = 0, sigma_a_per_mm = 0;  // reduced, §3.3
  double sigma_t_per_mm() const { return sigma_s_per_mm + sigma_a_per_mm; }
  double albedo() const { return sigma_s_per_mm / sigma_t_per_mm(); }
};

struct SceneMaterial {
  std::string name;
  double eta = 1.41;
  double thickness_mm = std::numeric_limits<double>::infinity();
  std::vector<MediumBand> bands;
  void validate() const;
  // The slab thickness written to the scene, mm (the semi-infinite rule above).
  double slab_thickness_mm() const;
};

SceneMaterial material_from_fit(const Measurement& m, const fit::MaterialFit& fit);
SceneMaterial material_from_recipe(const recipe::Recipe& r, const fit::PigmentSet& pigments, double eta);

struct ExportOptions {
  enum class Colour { kSpectrum, kRgb };
  enum class Lighting { kReflectance45, kBeam };
  double scene_unit_mm = 1.0;
  Colour colour = Colour::kSpectrum;
  Lighting lighting = Lighting::kReflectance45;
  double beam_radius_mm = 0.5;  // §3.4: the 1 mm contact fibre
  double slab_mm = 100.0;
  double view_mm = 40.0;
  int width_px = 256, height_px = 256;
  int samples_per_pixel = 256;
  int max_depth = 1024;
  void validate() const;
};

ExportOptions::Colour parse_colour(const std::string& name);      // "spectrum", "rgb"
ExportOptions::Lighting parse_lighting(const std::string& name);  // "reflectance45", "beam"

// A band quantity interpolated linearly in wavelength at lambda_nm (clamped to the end bands).
double interpolate_bands(const std::vector<double>& centres_nm, const std::vector<double>& values,
                         double lambda_nm);

struct SceneMesh {
  std::vector<std::array<double, 3>> vertices_mm;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  void validate() const;
};

std::string mitsuba3_xml(const SceneMaterial& material, const ExportOptions& options,
                         const SceneMesh* mesh = nullptr, const std::string& mesh_file = "");
std::string ply_binary(const SceneMesh& mesh, const ExportOptions& options);
std::string pbrt_v4_scene(const SceneMaterial& material, const ExportOptions& options,
                          const SceneMesh* mesh = nullptr);

}  // namespace appfab::scene
