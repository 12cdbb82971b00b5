// Grain statistics and the homogeneous medium of a packed aggregate (spec §5.1–5.2, after Meng et al.
// 2015): rays traced through one randomly rotated dielectric grain inside its bounding sphere.
//
// Contract
//   GrainOptions: shape (a sphere, or a closed triangle mesh, checked as MeshShape of shape.h), ior (> 1, the
//   grain's refractive index in vacuum/air), absorption_per_mm (>= 0, inside the grain), radius_mm (> 0,
//   the bounding sphere's radius; a mesh is scaled about its bounding sphere's centre to it), rays
//   ([1000, 1e9]), seed, bins of cos(theta) for the phase table ([8, 100000]), threads (0 = all).
//   trace_grain(options) shoots rays at the bounding sphere from uniformly random directions (a random
//   rotation of the grain is a random incidence direction), uniform over the sphere's cross-section disk;
//   a hitting ray is traced through the grain's dielectric interfaces (unpolarised Fresnel reflectance,
//   reflection or refraction chosen with its probability at every interface, Snell, internal absorption
//   e^{-absorption l} along every internal chord) until it leaves. Results:
//     hit_probability   fraction of rays that meet the grain (1 for a sphere; the mean projected area
//                       over pi r^2 for a mesh: 1/4 of its surface over pi r^2 when convex, Cauchy)
//     albedo            mean weight leaving a hit grain (1 - absorbed fraction)
//     phase             tabulated exit-direction distribution p(cos theta) (theta from the incidence
//                       direction), weighted by the exit weight; g its mean cosine
//     order_energy[p]   energy leaving after p internal chords per hit (p = 0: external reflection,
//                       1: direct transmission, 2: one internal reflection, ...; the last entry holds
//                       the orders >= kMaxOrders - 1), order_phase[p] their own cos(theta) histograms
//   Determinism: fixed blocks of rays with their own streams (optics/rng.h): independent of threads.
//   Errors: Error(kInvalidArgument) naming the field (ior <= 1, absorption < 0 ("negative absorption"),
//   radius, rays, bins out of range); MeshShape's errors for a non-closed mesh.
//
//   medium_from_grain(grain, packing, radius_mm, formula): the homogeneous medium of a random packing
//   with packing rate f = packing (volume fraction of bounding spheres, (0, 0.74): 0.7405 is the densest
//   sphere packing, Kepler/Hales, Error(kInvalidArgument) at or above it) of grains of bounding radius
//   radius_mm: number density n = f / (4/3 pi r^3), cross-section P_hit pi r^2, so
//     point theory        sigma_t = n P_hit pi r^2 = 3 f P_hit / (4 r)
//     void-corrected      sigma_t = 3 f P_hit / (4 r (1 - f))  (packed beds of large spheres, J. Heat
//                         Transfer 126(6), 2004: extinction exceeds point theory by about the void
//                         fraction; ../shared/notes/granular-media.md)
//   albedo = grain albedo, phase = grain phase table. The grain's statistics are scale-free when the
//   optical thickness absorption_per_mm * radius_mm is kept: a radius_mm other than the traced one
//   scales the grain's absorption as 1 / radius. diffusion(): the §5.2 parameters (diffusion.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "appfab/granular/diffusion.h"
#include "appfab/granular/phase.h"
#include "appfab/granular/shape.h"
#include "appfab/granular/vpt.h"

namespace appfab::granular {

inline constexpr int kMaxOrders = 8;
inline constexpr double kMaxSpherePacking = 0.74;  // just below pi / sqrt(18) = 0.74048

struct GrainOptions {
  std::optional<mesh::Solid> mesh;  // empty: a sphere
  std::string mesh_name = "mesh";   // names the mesh in errors (a file name)
  double ior = 1.31;                // ice
  double absorption_per_mm = 0;
  double radius_mm = 0.1;
  std::uint64_t rays = 1000000;
  std::uint64_t seed = 1;
  int bins = 180;
  int threads = 0;
  void validate() const;
};

struct GrainStats {
  double hit_probability = 0, hit_probability_stderr = 0;
  double albedo = 0, g = 0;
  PhaseFunction phase;
  std::vector<double> phase_table;               // normalised density per bin of cos(theta) (phase.table())
  std::vector<double> order_energy;              // per hit, kMaxOrders entries
  std::vector<std::vector<double>> order_phase;  // per order: energy per hit in each cos bin
  std::uint64_t rays = 0, hits = 0;
  double radius_mm = 0, absorption_per_mm = 0, ior = 0;
  double seconds = 0;
};

GrainStats trace_grain(const GrainOptions& options);

enum class ExtinctionFormula { kPointTheory, kVoidCorrected };

Medium medium_from_grain(const GrainStats& grain, double packing, double radius_mm,
                         ExtinctionFormula formula);

}  // namespace appfab::granular
