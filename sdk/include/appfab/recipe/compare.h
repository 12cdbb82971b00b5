// Target–replica comparison (spec §3.9.2, Tables A.1/A.2): how far a fabricated (or predicted)
// replica's measurement is from its target's, in the appearance distance of eq. 3.7, its reflectance
// part and its profile-shape part (eq. 3.9), per band and summed, plus the colour difference ΔE00.
//
// Contract
//   compare_measurements(target, replica, options): both measurements must hold the same bands
//   (count and centres within kBandCentreToleranceNm, core/bands.h), the same thickness (relative
//   difference <= options.thickness_tolerance, or both semi-infinite) and the same relative index eta
//   (within 1e-6) — the spec compares replicas made "with the same shape and thickness, d, as its
//   corresponding target" — else Error(kInvalidArgument) naming both files and the value at fault.
//   Per band λ, with the target's §3.5.2 fitting interval [r0, r1] (its stored fit_range_mm, else the
//   one rule of optics/fit_range.h) and the replica's profile linearly interpolated at the target's
//   radii (fit::measured_distance):
//     rho   = (ρ̄_rep − ρ̄_tgt)²                         Table A.1/A.2 column "ρ"
//     shape = E(R̄_rep, R̄_tgt) of eq. 3.9               column "Shape"
//     total = rho + shape = F of eq. 3.7                column "Total"
//   and `sum` adds them over bands (the tables' per-target values are these sums, eq. 3.14).
//   The colour: the ρ̄ of both seen from air (F_t(0)(1 − 2C1(1/η)) ρ̄, recipe/color.h), reconstructed
//   from Gaussian bands at the band centres (color::default_reconstructor) and integrated under each
//   illuminant of options.illuminants (default planck:4700, the spec's shadow-edge lamp, and D65):
//   CIELAB of both and CIEDE2000 between them. An illuminant name the colour library does not know is
//   Error(kInvalidArgument) naming it.
//   Errors also: those of the fitting-range rule (a band with too few usable profile samples, naming
//   the target and the band).
//   write_comparison_svg(): two panels — the mean-normalised profiles of both over the target's
//   fitting interval, per band (log y), and ρ̄ of both as bars per band; atomic write.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "appfab/color/colorimetry.h"
#include "appfab/fit/forward.h"
#include "appfab/io/measurement.h"
#include "appfab/optics/fit_range.h"

namespace appfab::recipe {

struct CompareOptions {
  std::vector<std::string> illuminants = {"planck:4700", "D65"};
  double thickness_tolerance = 0.01;  // relative: a replica cast in the target's mould
  optics::FitRangeOptions range;      // the §3.5.2 rule for targets without a stored range
  void validate() const;
};

struct BandComparison {
  double centre_nm = 0.0;
  double rho_target = 0.0, rho_replica = 0.0;
  std::array<double, 2> range_mm{0, 0};  // the target's fitting interval
  fit::Distance distance;                // total (F), rho, shape
};

struct ColourComparison {
  std::string illuminant;
  color::Lab target, replica;
  double delta_e00 = 0.0;
};

struct Comparison {
  std::string target, replica;  // sample names
  double thickness_mm = 0.0;
  std::vector<BandComparison> bands;
  fit::Distance sum;  // over bands (eq. 3.14)
  std::vector<ColourComparison> colour;
};

// `target_what` / `replica_what` name the inputs in errors ("target 'T.json'").
Comparison compare_measurements(const Measurement& target, const std::string& target_what,
                                const Measurement& replica, const std::string& replica_what,
                                const CompareOptions& options = {});

nlohmann::json to_json(const Comparison& c);

void write_comparison_svg(const std::string& path, const Measurement& target, const Measurement& replica,
                          const Comparison& c);

}  // namespace appfab::recipe
