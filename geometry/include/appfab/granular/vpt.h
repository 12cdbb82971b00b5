// Volumetric path tracing (VPT) through the homogeneous medium that stands in for a granular aggregate,
// with the optional switch to the diffusion approximation deep inside (spec §5.1, §5.3–5.4).
//
// Contract
//   run_vpt(shape, medium, beam, options) traces options.photons weighted photons of a pencil beam
//   (beam.origin_mm outside the medium, unit beam.direction; Error(kInvalidArgument) "beam: misses the
//   medium" when the ray does not hit it) through the medium bounded by `shape` (shape.h). The boundary
//   is index matched (eta = 1: the grains' refraction is inside their statistics, §5.4): no Fresnel
//   term. Free paths -ln(u) / sigma_t, implicit capture (the weight keeps the albedo at every vertex,
//   the rest is absorbed) and Russian roulette below 1e-4 with survival 1/10, as the project's MC engine
//   (optics/mc.h); the phase function is HG or tabulated (phase.h). A path that leaves a non-convex
//   mesh and meets it again re-enters (the gap is vacuum).
//   Diffusion switch (options.diffusion.enabled): at a vertex whose nearest boundary point is farther
//   than k d_DA (k = diffusion.distance_scale, d_DA of diffusion.h, §5.3), the walk leaves for the DA:
//   the collision's scattered weight becomes an isotropic point source (optionally moved along the
//   incoming direction by g / (sigma_t (1 - g)), diffusion.shift_source: our own variant for forward
//   scattering, not the spec's); the nearest boundary point and normal give the near plane (depth z_r);
//   an auxiliary ray along the inward normal gives the far boundary (z_a, §5.4) and the slab thickness
//   z_r + z_a; the multipole of diffusion.h samples the side and the exit radius; the exit point is the
//   point of the tangent plane at that radius, moved to the nearest boundary point; VPT resumes there
//   (the path leaves outward, cosine-distributed, and may re-enter a non-convex mesh).
//   Tallies (per incident photon, with standard errors over photons):
//     reflectance     weight leaving where the outward normal faces the entry normal (n . n_entry > 0:
//                     the top of a slab, the lit hemisphere of a sphere)
//     transmittance   the rest of the escaping weight; absorbed: weight lost to absorption (VPT and DA)
//     high_order_reflectance  the part of the reflectance that left after more than
//                     options.low_order_events scattering events, or through the DA
//     R_per_mm2       reflectance per mm^2 in r_bins annuli of the distance |exit - entry| (the slab's
//                     radius; the chord on a sphere), bin centres r_mm
//     events          scattering vertices traced by VPT (the deterministic cost proxy), da_evaluations
//   Determinism: photons run in fixed blocks of kVptBlockPhotons, block k from optics::Rng(seed, k)
//   (optics/rng.h), tallies merged in block order: results depend on seed and photon count only, never
//   on options.threads (0 = all cores). Long runs show a progress line (core/progress.h).
//   Errors: Error(kInvalidArgument) naming the field (validate()).
#pragma once

#include <cstdint>
#include <vector>

#include "appfab/granular/phase.h"
#include "appfab/granular/shape.h"

namespace appfab::granular {

struct Medium {
  double sigma_t_per_mm = 1;  // extinction, finite and > 0
  double albedo = 0.9;        // sigma_s / sigma_t, [0, 1]
  PhaseFunction phase;        // HG g = 0 by default
  void validate() const;
};

struct Beam {
  Vec3 origin_mm{0, 0, -1};
  Vec3 direction{0, 0, 1};  // unit length (within 1e-9)
  void validate() const;
};

struct DiffusionSwitch {
  bool enabled = false;
  double distance_scale = 1;  // k of k d_DA, >= 0.25
  bool shift_source = false;  // move the DA source by g / (sigma_t (1 - g)) along the incoming direction
};

inline constexpr std::uint64_t kVptBlockPhotons = 4096;
// The most photons of one run: 1e10, as the MC engine (optics::kMaxMcPhotons).
inline constexpr std::uint64_t kMaxVptPhotons = 10000000000ULL;

struct VptOptions {
  std::uint64_t photons = 100000;  // [1, kMaxVptPhotons]
  std::uint64_t seed = 1;
  int threads = 0;           // 0 = all cores; results never depend on it
  double r_max_mm = 10;      // > 0
  int r_bins = 50;           // [1, 100000]
  int low_order_events = 3;  // >= 0
  DiffusionSwitch diffusion;
  void validate() const;
};

struct VptResult {
  double reflectance = 0, reflectance_stderr = 0, transmittance = 0, transmittance_stderr = 0, absorbed = 0;
  double high_order_reflectance = 0, high_order_reflectance_stderr = 0;
  std::vector<double> r_mm, R_per_mm2, R_stderr;
  std::uint64_t photons = 0, events = 0, da_evaluations = 0;
  double events_per_photon = 0, da_per_photon = 0;
  double d_da_mm = 0;  // the switch distance used (k d_DA), 0 when the switch is off
  double seconds = 0;
  int threads_used = 0;
};

VptResult run_vpt(const Shape& shape, const Medium& medium, const Beam& beam, const VptOptions& options);

}  // namespace appfab::granular
