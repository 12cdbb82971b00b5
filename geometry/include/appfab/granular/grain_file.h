// The grain statistics file "appfab.grain" (docs/formats.md): what `appfab granular grain` writes and
// `appfab granular medium` reads.
//
// Contract
//   grain_to_json(stats, shape_name) -> the document: format, version 1, shape ("sphere" or the mesh's
//   file name), ior, absorption_per_mm, radius_mm, rays, hits, hit_probability (+ _stderr), albedo, g,
//   phase_cos_bins (the bin count) with phase_density (normalised p(cos theta) per bin), and
//   order_energy (per hit, orders 0 .. kMaxOrders - 1). write_grain_file writes it atomically.
//   read_grain_file(path): the statistics back (phase rebuilt as a tabulated PhaseFunction), every
//   field through io/json_fields.h: "'g.json': albedo: 1.5: must be in [0, 1]", hit_probability in
//   (0, 1], radius_mm > 0, absorption_per_mm >= 0, ior > 1, phase_density: phase_cos_bins finite values
//   >= 0, not all 0. Errors: Error(kFormat) / Error(kIo) naming the file and field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "appfab/granular/grain.h"

namespace appfab::granular {

inline constexpr int kGrainFileVersion = 1;

nlohmann::json grain_to_json(const GrainStats& stats, const std::string& shape_name);
void write_grain_file(const std::string& path, const GrainStats& stats, const std::string& shape_name);
GrainStats read_grain_file(const std::string& path);

}  // namespace appfab::granular
