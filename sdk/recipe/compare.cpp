// Target–replica comparison (spec §3.9.2, Tables A.1/A.2; eq. 3.7, 3.9).
#include "appfab/recipe/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "appfab/color/band_colorimeter.h"
#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/difference.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/fit/single.h"
#include "appfab/fit/validation.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/plot.h"
#include "appfab/recipe/color.h"
#include "text.h"

namespace appfab::recipe {
namespace {

using detail::num;

std::string thickness_text(double d) { return std::isinf(d) ? std::string("inf") : num(d) + " mm"; }

nlohmann::json distance_json(const fit::Distance& d) {
  return {{"total", d.total}, {"rho", d.rho}, {"shape", d.shape}};
}

}  // namespace

void CompareOptions::validate() const {
  require(std::isfinite(thickness_tolerance) && thickness_tolerance >= 0 && thickness_tolerance < 1,
          "thickness_tolerance", thickness_tolerance, "must be in [0, 1)");
  require(!illuminants.empty(), "illuminants", 0, "must name at least one illuminant");
  range.validate();
}

Comparison compare_measurements(const Measurement& target, const std::string& target_what,
                                const Measurement& replica, const std::string& replica_what,
                                const CompareOptions& o) {
  o.validate();
  check_band_centres(target.band_centres_nm(), target_what, replica.band_centres_nm(), replica_what);
  const double dt = target.thickness_mm, dr = replica.thickness_mm;
  const bool same_thickness =
      (std::isinf(dt) && std::isinf(dr)) ||
      (std::isfinite(dt) && std::isfinite(dr) && std::abs(dt - dr) <= o.thickness_tolerance * dt);
  if (!same_thickness)
    throw Error(ErrorCode::kInvalidArgument,
                "thickness_mm: " + thickness_text(dt) + " in " + target_what + " but " + thickness_text(dr) +
                    " in " + replica_what + ": a replica is compared at its target's thickness (tolerance " +
                    num(o.thickness_tolerance * 100) + " %)");
  if (std::abs(target.eta - replica.eta) > 1e-6)
    throw Error(ErrorCode::kInvalidArgument, "eta: " + num(target.eta) + " in " + target_what + " but " +
                                                 num(replica.eta) + " in " + replica_what);
  Comparison c;
  c.target = target.sample;
  c.replica = replica.sample;
  c.thickness_mm = dt;
  std::vector<double> rho_t, rho_r;
  for (std::size_t b = 0; b < target.bands.size(); ++b) {
    const BandMeasurement& tb = target.bands[b];
    const BandMeasurement& rb = replica.bands[b];
    BandComparison bc;
    bc.centre_nm = tb.centre_nm;
    bc.rho_target = tb.rho;
    bc.rho_replica = rb.rho;
    rho_t.push_back(tb.rho);
    rho_r.push_back(rb.rho);
    if (!tb.r_mm.empty() && !rb.r_mm.empty()) {
      bc.range_mm = fit::find_fit_range(tb, o.range);
      // Every sample of the interval (no thinning): the distance is reported, not minimised.
      const fit::BandTarget t = fit::make_band_target(target, b, bc.range_mm,
                                                      target_what + " band " + num(tb.centre_nm) + " nm", 0);
      bc.distance = fit::measured_distance(t, rb);  // eq. 3.7 with E of eq. 3.9
    } else {
      bc.distance.rho = (rb.rho - tb.rho) * (rb.rho - tb.rho);
      bc.distance.total = bc.distance.rho;
    }
    c.sum.total += bc.distance.total;
    c.sum.rho += bc.distance.rho;
    c.sum.shape += bc.distance.shape;
    c.bands.push_back(bc);
  }
  const color::BandColorimeter* meter = nullptr;
  std::vector<color::BandColorimeter> meters;
  const color::Reconstructor reconstructor =
      color::default_reconstructor(color::gaussian_band_responses(target.band_centres_nm()));
  for (const std::string& name : o.illuminants) {
    meters.emplace_back(reconstructor, color::illuminant(name),
                        RecipeColorModel::reflectance_per_rho(target.eta));
    meter = &meters.back();
    ColourComparison cc;
    cc.illuminant = name;
    cc.target = meter->lab(rho_t);
    cc.replica = meter->lab(rho_r);
    cc.delta_e00 = color::ciede2000(cc.target, cc.replica);
    c.colour.push_back(cc);
  }
  return c;
}

nlohmann::json to_json(const Comparison& c) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : c.bands)
    bands.push_back({{"centre_nm", b.centre_nm},
                     {"rho_target", b.rho_target},
                     {"rho_replica", b.rho_replica},
                     {"fit_range_mm", b.range_mm},
                     {"distance", distance_json(b.distance)}});
  nlohmann::json colour = nlohmann::json::array();
  for (const auto& cc : c.colour)
    colour.push_back({{"illuminant", cc.illuminant},
                      {"lab_target", {cc.target.L, cc.target.a, cc.target.b}},
                      {"lab_replica", {cc.replica.L, cc.replica.a, cc.replica.b}},
                      {"delta_e00", cc.delta_e00}});
  nlohmann::json j = {
      {"target", c.target},
      {"replica", c.replica},
      {"bands", bands},
      {"sum", distance_json(c.sum)},
      {"colour", colour},
      {"columns", "Total = F of eq. 3.7, rho = (rho - rho')^2, Shape = E of eq. 3.9 (Tables A.1/A.2)"}};
  j["thickness_mm"] = std::isinf(c.thickness_mm) ? nlohmann::json(nullptr) : nlohmann::json(c.thickness_mm);
  return j;
}

void write_comparison_svg(const std::string& path, const Measurement& target, const Measurement& replica,
                          const Comparison& c) {
  // Panel 1: mean-normalised profiles over the target's interval (what eq. 3.9 compares).
  SvgPlot profiles("Profiles over the target's fitting interval (each / its mean there)", "r (mm)",
                   "R_d / mean");
  profiles.set_log_y(true);
  static const char* palette[] = {"#1f4fd1", "#12a4b5", "#2e9d2e", "#e08a12",
                                  "#c62828", "#7b1fa2", "#555555"};
  bool any_profile = false;
  for (std::size_t b = 0; b < c.bands.size(); ++b) {
    const auto& range = c.bands[b].range_mm;
    if (!(range[1] > range[0])) continue;
    const std::string colour = palette[b % 7];
    for (int which = 0; which < 2; ++which) {
      const BandMeasurement& bm = which == 0 ? target.bands[b] : replica.bands[b];
      PlotSeries s;
      s.label = num(bm.centre_nm) + " nm " + (which == 0 ? "target" : "replica");
      s.color = colour;
      s.markers = which == 1;
      double sum = 0;
      int n = 0;
      for (std::size_t i = 0; i < bm.r_mm.size(); ++i)
        if (bm.r_mm[i] >= range[0] && bm.r_mm[i] <= range[1] && bm.profile[i] > 0) {
          s.x.push_back(bm.r_mm[i]);
          s.y.push_back(bm.profile[i]);
          sum += bm.profile[i];
          ++n;
        }
      if (n == 0) continue;
      for (double& y : s.y) y /= sum / n;
      profiles.add(std::move(s));
      any_profile = true;
    }
  }
  // Panel 2: ρ̄ bars per band, target and replica side by side.
  const int w = 720, h = 480;
  std::ostringstream bars;
  double rho_max = 0;
  for (const auto& b : c.bands) rho_max = std::max({rho_max, b.rho_target, b.rho_replica});
  if (!(rho_max > 0)) rho_max = 1;
  const double left = 70, right = 20, top = 40, bottom = 60;
  const double pw = w - left - right, ph = h - top - bottom;
  const double slot = pw / std::max<std::size_t>(1, c.bands.size());
  bars << "<svg xmlns=\"http://www.w3.org/2000/svg\" x=\"" << (any_profile ? w : 0) << "\" y=\"0\" width=\""
       << w << "\" height=\"" << h << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
       << "<text x=\"" << w / 2 << "\" y=\"22\" text-anchor=\"middle\" font-family=\"sans-serif\" "
       << "font-size=\"15\">rho per band: target (solid) and replica (hatched); sum F = " << c.sum.total
       << "</text>\n<line x1=\"" << left << "\" y1=\"" << top + ph << "\" x2=\"" << left + pw << "\" y2=\""
       << top + ph << "\" stroke=\"black\"/>\n<line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left
       << "\" y2=\"" << top + ph << "\" stroke=\"black\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = rho_max * k / 4, y = top + ph - ph * k / 4;
    char label[32];
    std::snprintf(label, sizeof label, "%.3g", v);
    bars << "<text x=\"" << left - 6 << "\" y=\"" << y + 4
         << "\" text-anchor=\"end\" font-family=\"sans-serif\" "
         << "font-size=\"11\">" << label << "</text>\n";
  }
  bars << "<defs><pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
       << "patternTransform=\"rotate(45)\"><rect width=\"3\" height=\"6\" fill=\"#888\"/></pattern></defs>\n";
  for (std::size_t b = 0; b < c.bands.size(); ++b) {
    const double x0 = left + slot * b + slot * 0.15, bw = slot * 0.33;
    const std::string colour = palette[b % 7];
    const double ht = ph * c.bands[b].rho_target / rho_max, hr = ph * c.bands[b].rho_replica / rho_max;
    bars << "<rect x=\"" << x0 << "\" y=\"" << top + ph - ht << "\" width=\"" << bw << "\" height=\"" << ht
         << "\" fill=\"" << colour << "\"/>\n<rect x=\"" << x0 + bw << "\" y=\"" << top + ph - hr
         << "\" width=\"" << bw << "\" height=\"" << hr << "\" fill=\"" << colour
         << "\" fill-opacity=\"0.45\" stroke=\"" << colour << "\"/>\n<rect x=\"" << x0 + bw << "\" y=\""
         << top + ph - hr << "\" width=\"" << bw << "\" height=\"" << hr
         << "\" fill=\"url(#hatch)\" fill-opacity=\"0.5\"/>\n"
         << "<text x=\"" << x0 + bw << "\" y=\"" << top + ph + 18 << "\" text-anchor=\"middle\" "
         << "font-family=\"sans-serif\" font-size=\"12\">" << num(c.bands[b].centre_nm) << " nm</text>\n"
         << "<text x=\"" << x0 + bw << "\" y=\"" << top + ph + 34 << "\" text-anchor=\"middle\" "
         << "font-family=\"sans-serif\" font-size=\"10\">F " << c.bands[b].distance.total << "</text>\n";
  }
  bars << "</svg>\n";
  std::ostringstream doc;
  const int total_w = any_profile ? 2 * w : w;
  doc << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << total_w << "\" height=\"" << h << "\">\n";
  if (any_profile) {
    std::string p = profiles.to_svg(w, h);
    const auto head = p.find("<svg");
    if (head != std::string::npos) p.insert(head + 4, " x=\"0\" y=\"0\"");
    const auto decl = p.find("<?xml");
    if (decl != std::string::npos) p.erase(decl, p.find("?>", decl) + 2 - decl);
    doc << p << "\n";
  }
  doc << bars.str() << "</svg>\n";
  write_file_atomic(path, doc.str());
}

}  // namespace appfab::recipe
