// Band centres where two files meet: a pigment set and a target measurement, a calibration and the
// run it is applied to, a pigment set and a database. Values are indexed by band; the centres
// (nm) travel with the data (docs/conventions.md, "Units"), so they are compared, never assumed.
//
// Contract
//   check_band_centres(a_nm, a_what, b_nm, b_what, tolerance_nm) returns when a and b hold the same
//   number of bands and |a[i] − b[i]| <= tolerance_nm for every band i; otherwise it throws
//   Error(kInvalidArgument) naming both sides and the first band at fault:
//     "band 0: 400 nm in pigments 'P.json' but 465 nm in target 'T.json' (tolerance 0.5 nm)".
//   `a_what` / `b_what` name the files ("pigments 'P.json'"). Non-finite centres never match.
//   kBandCentreToleranceNm: the instrument's bands are 50 nm apart (data/device/default.json) and
//   every appfab file copies the device geometry's nominal centres, so the only legitimate
//   difference is rounding in a hand-written file; 0.5 nm allows that and nothing else (the same
//   tolerance the database and virtual-sample readers use).
#pragma once

#include <string>
#include <vector>

namespace appfab {

inline constexpr double kBandCentreToleranceNm = 0.5;

void check_band_centres(const std::vector<double>& a_nm, const std::string& a_what,
                        const std::vector<double>& b_nm, const std::string& b_what,
                        double tolerance_nm = kBandCentreToleranceNm);

}  // namespace appfab
