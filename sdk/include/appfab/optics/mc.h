// Monte Carlo photon transport in a layered slab: the brute-force reference of the spec (§3.3, eq. 3.2;
// Wang, Jacques & Zheng 1995, "MCML — Monte Carlo modeling of light transport in multi-layered
// tissues"). Henyey-Greenstein phase function, index-mismatched interfaces, implicit capture with
// Russian roulette (unbiased), radial tallies with standard errors.
//
// Contract
//   run_mc(slab, source, options) traces options.photons photon packets through slab.layers (top to
//   bottom; z = 0 at the top surface, z grows into the medium) between an ambient medium of index
//   slab.eta_above and one of index slab.eta_below. Each layer has its own (non-reduced) albedo in
//   [0, 1], extinction sigma_t_per_mm >= 0 (0 = clear), HG anisotropy g in (-1, 1), index eta > 0 and
//   thickness_mm > 0 (+infinity allowed for the last layer only: semi-infinite).
//   Sources (McSource): kPencil — a collimated beam from the ambient above at incidence_deg in [0, 90)
//   hitting the origin; its Fresnel reflection is the specular_reflectance and the rest enters, refracted.
//   kDisk — the same beam spread uniformly over a disk of disk_radius_mm centred on the origin (the 1 mm
//   fibre of §3.4). kInside — the packet starts just below the top boundary with unit weight, travelling
//   along the refracted incidence direction (normal by default): no entry Fresnel, specular = 0. This is
//   the "light inside the surface" convention of eq. 3.2 (see rho_table.h).
//   Results (fractions of the incident power; per-photon averages with standard errors = sample standard
//   deviation / sqrt(photons)):
//     specular_reflectance   Fresnel reflection at entry (0 for kInside)
//     diffuse_reflectance    all weight escaping through the top after entering (as MCML's Rd, including
//                            unscattered light reflected by a lower interface; unscattered_reflectance)
//     transmittance          all weight escaping through the bottom (MCML's Tt: unscattered included,
//                            unscattered_transmittance)
//     absorbed               weight deposited in the layers (absorbed_per_layer)
//   r_mm are bin centres of options.r_bins annuli of width r_max_mm / r_bins around the origin;
//   R_per_mm2 / T_per_mm2 are the escaping weight per incident photon per mm^2 of each annulus, with
//   standard errors. photons_per_second is the measured throughput of this call.
//   Determinism: photons are traced in fixed chunks of 16384, chunk k from its own random stream derived
//   from (seed, k) (SplitMix64 -> xoshiro256++), and chunk tallies are merged in chunk order, so every
//   result depends only on seed and photon count, never on the thread count (bit-identical) nor on the
//   number of MPI processes (McOptions::executor; the chunks are the blocks of core/blocks.h).
//   Errors: Error(kInvalidArgument) naming the field for any value out of range (validate()), a
//   photon count above kMaxMcPhotons included.
#pragma once

#include <cstdint>
#include <vector>

namespace appfab {
class BlockExecutor;
}

namespace appfab::optics {

struct McLayer {
  double albedo = 0.9;          // sigma_s / sigma_t, [0, 1]
  double sigma_t_per_mm = 1.0;  // extinction (non-reduced), >= 0
  double g = 0.0;               // Henyey-Greenstein mean cosine, (-1, 1)
  double eta = 1.41;            // refractive index of the layer
  double thickness_mm = 1.0;    // > 0, +inf only for the last layer
};

struct McSlab {
  std::vector<McLayer> layers;
  double eta_above = 1.0, eta_below = 1.0;
  void validate() const;
};

struct McSource {
  enum Kind { kPencil, kDisk, kInside } kind = kPencil;
  double incidence_deg = 0;     // [0, 90)
  double disk_radius_mm = 0.5;  // kDisk only, > 0
  void validate() const;
};

// The most photon packets one run may trace: about 6.5e5 photons per CPU second were measured
// (albedo 0.9, semi-infinite: 2e6 photons in 3.1 s of user time), so 1e10 is some 4 CPU hours, the
// longest run anyone waits for; its standard errors (~1e-5 relative) are below every use in appfab
// (docs/conventions.md, "Work limits").
inline constexpr std::uint64_t kMaxMcPhotons = 10000000000ULL;

struct McOptions {
  std::uint64_t photons = 100000;  // [1, kMaxMcPhotons]
  std::uint64_t seed = 1;
  int threads = 0;         // 0 = all hardware threads; results never depend on it
  double r_max_mm = 10.0;  // > 0
  int r_bins = 100;        // [1, 100000]
  // Who traces the chunks: nullptr = this process's `threads` threads; an MPI executor (sdk/mpi) spreads
  // them over the job's processes, `threads` each. Results never depend on it (core/blocks.h).
  const BlockExecutor* executor = nullptr;
  void validate() const;
};

struct McResult {
  double specular_reflectance = 0, diffuse_reflectance = 0, diffuse_reflectance_stderr = 0;
  double transmittance = 0, transmittance_stderr = 0, absorbed = 0;
  double unscattered_reflectance = 0, unscattered_transmittance = 0;
  std::vector<double> absorbed_per_layer;
  std::vector<double> r_mm, R_per_mm2, R_stderr, T_per_mm2, T_stderr;
  double photons_per_second = 0;
  std::uint64_t photons = 0;
  int threads_used = 0;
};

McResult run_mc(const McSlab& slab, const McSource& source, const McOptions& options);

}  // namespace appfab::optics
