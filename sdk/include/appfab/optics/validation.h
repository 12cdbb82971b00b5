// Appendix A validation of the forward optics: the heavy checks that do not belong in unit tests.
//
// Contract
//   run_validation(options) writes into options.out_dir (created if needed):
//     fig_a1_reflectance_error.svg  relative error of the diffuse-reflectance models (classical dipole
//                                   with exact Fresnel A, quantized diffusion total, the rho table) against
//                                   the exact transport solution, semi-infinite, eta = 1.41, vs albedo (Fig.
//                                   A.1)
//     fig_a1_table_holdout.svg      the table rebuilt from every other node in both axes (4x fewer nodes),
//                                   its error at the removed nodes (Fig. A.1 right)
//     fig_a2_profile_<k>.svg        QD profile vs Monte Carlo (kInside source, isotropic reduced medium) for
//     a
//                                   few (albedo, sigma_t, d) (Fig. A.2)
//     validation.json               every number behind the figures, and "table_for_eta": the tables
//                                   RhoTable::for_eta gives between the shipped indices (eta 1.33 ...
//                                   1.58) against the exact solver, at nodes and at cell centres
//   and returns the same JSON. Monte Carlo uses options.photons per profile, seed options.seed.
//   Runtime: about a minute at 2e6 photons on 2 cores. Errors: Error(kIo) if out_dir cannot be written.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace appfab::optics {

struct ValidationOptions {
  std::string out_dir = "docs/optics";
  std::uint64_t photons = 2000000;
  std::uint64_t seed = 1;
  void validate() const;
};

nlohmann::json run_validation(const ValidationOptions& options);

}  // namespace appfab::optics
