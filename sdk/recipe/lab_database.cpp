// The lab's database: §3.5.1 design from nominal or pilot-estimated pigments, build, add (§3.9.2).
#include "appfab/recipe/lab_database.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "appfab/core/bands.h"
#include "appfab/core/error.h"
#include "appfab/fit/single.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/optics/qd.h"
#include "text.h"

namespace appfab::recipe {
namespace {

using detail::num;

std::string percent(double v) { return num(v * 100) + " %"; }

// Predicted appearance of one mix: ρ per band (eq. 3.2) and the fibre-lit QD profile (eq. 3.1) on a
// fixed radial grid from the first visible radius.
struct Appearance {
  std::vector<double> rho;
  std::vector<std::vector<double>> profile;  // [band][r]
  std::vector<double> sigma_t;               // per band, 1/mm
};

class Predictor {
 public:
  Predictor(const fit::PigmentSet& s, const fit::ForwardModel& model, const DesignOptions& o)
      : s_(s), model_(model), o_(o) {
    constexpr double kStepMm = 0.1, kSpanMm = 20.0;
    for (double r = o.first_visible_mm; r <= o.first_visible_mm + kSpanMm + 1e-9; r += kStepMm)
      r_.push_back(r);
    disk_ = optics::detail::disk_quadrature(r_, 0.5 * o.fibre_diameter_mm);
    // The eq. 3.9 interval of the design: the first min_profile_mm of visible profile.
    for (std::size_t i = 0; i < r_.size() && r_[i] <= o.first_visible_mm + o.min_profile_mm + 1e-9; ++i)
      n_shape_ = i + 1;
  }

  Appearance operator()(const std::vector<double>& c) const {
    Appearance a;
    for (std::size_t b = 0; b < s_.num_bands(); ++b) {
      const fit::MixedParameters mp = s_.mix(c, b);
      const double st = mp.sigma_t_per_mm(), albedo = mp.albedo();
      a.sigma_t.push_back(st);
      a.rho.push_back(model_.rho(albedo, st, o_.thickness_mm));
      std::vector<double> p(r_.size());
      optics::qd_gaussians(albedo, st, model_.eta, o_.thickness_mm).disk_profile(disk_, r_.size(), p.data());
      a.profile.push_back(std::move(p));
    }
    return a;
  }

  // The shortest measurable profile over bands, mm (the grid's span when it never sinks below).
  double profile_length_mm(const Appearance& a) const {
    double shortest = r_.back() - r_.front();
    const double floor = std::pow(10.0, -o_.profile_decades);
    for (const auto& p : a.profile) {
      double len = r_.back() - r_.front();
      for (std::size_t i = 1; i < r_.size(); ++i)
        if (!(p[i] >= floor * p[0])) {
          len = r_[i - 1] - r_.front();
          break;
        }
      shortest = std::min(shortest, len);
    }
    return shortest;
  }

  // Σ_λ F (eq. 3.7, E of eq. 3.9 by the trapezoid rule over the design's interval).
  double distance(const Appearance& a, const Appearance& b) const {
    double total = 0;
    const std::size_t n = n_shape_;
    const double span = r_[n - 1] - r_[0];
    for (std::size_t l = 0; l < a.rho.size(); ++l) {
      total += (a.rho[l] - b.rho[l]) * (a.rho[l] - b.rho[l]);
      auto w = [&](std::size_t i) {
        const double lo = i > 0 ? r_[i] - r_[i - 1] : 0.0, hi = i + 1 < n ? r_[i + 1] - r_[i] : 0.0;
        return 0.5 * (lo + hi) / span;
      };
      double mu_a = 0, mu_b = 0;
      for (std::size_t i = 0; i < n; ++i) mu_a += w(i) * a.profile[l][i], mu_b += w(i) * b.profile[l][i];
      if (!(mu_a > 0) || !(mu_b > 0)) {
        total += 1.0;
        continue;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const double e = std::cbrt(std::max(0.0, a.profile[l][i]) / mu_a) -
                         std::cbrt(std::max(0.0, b.profile[l][i]) / mu_b);
        total += w(i) * e * e;
      }
    }
    return total;
  }

  double min_optical_thickness(const Appearance& a, std::size_t* band = nullptr) const {
    double m = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < a.sigma_t.size(); ++b)
      if (a.sigma_t[b] * o_.thickness_mm < m) {
        m = a.sigma_t[b] * o_.thickness_mm;
        if (band) *band = b;
      }
    return m;
  }

 private:
  const fit::PigmentSet& s_;
  const fit::ForwardModel& model_;
  const DesignOptions& o_;
  std::vector<double> r_;
  optics::detail::DiskQuadrature disk_;
  std::size_t n_shape_ = 0;
};

// Bisection on log c of a monotone predicate over [lo, hi]: the boundary where ok() changes,
// `want_low` = true returns the smallest c with ok(c), else the largest.
template <typename Ok>
double boundary(double lo, double hi, bool want_low, Ok ok) {
  double a = std::log(lo), b = std::log(hi);
  for (int it = 0; it < 48; ++it) {
    const double m = 0.5 * (a + b);
    const bool good = ok(std::exp(m));
    if (want_low ? good : !good)
      b = m;
    else
      a = m;
  }
  return std::exp(want_low ? b : a);
}

std::vector<double> geometric_levels(double lo, double hi, int n) {
  std::vector<double> v;
  if (n == 1) return {std::sqrt(lo * hi)};
  for (int k = 0; k < n; ++k) v.push_back(lo * std::pow(hi / lo, static_cast<double>(k) / (n - 1)));
  return v;
}

std::string level_name(const std::string& pigment, int k) { return pigment + "-" + std::to_string(k + 1); }

}  // namespace

void DesignOptions::validate() const {
  require(std::isfinite(thickness_mm) && thickness_mm > 0, "thickness_mm", thickness_mm,
          "must be finite and > 0");
  require(levels >= 1 && levels <= 20, "levels", levels, "must be in [1, 20]");
  require(white_levels >= 1 && white_levels <= 20, "white_levels", white_levels, "must be in [1, 20]");
  require(max_fraction > 0 && max_fraction <= kMasterBatchFraction, "max_fraction", max_fraction,
          "must be in (0, 0.05] (the master batch, §3.8)");
  require(white_fraction > 0 && white_fraction < max_fraction, "white_fraction", white_fraction,
          "must be in (0, max_fraction)");
  require(white_span >= 1 && white_span <= 1e4, "white_span", white_span, "must be in [1, 1e4]");
  require(min_distance > 0 && min_distance < 10, "min_distance", min_distance, "must be in (0, 10)");
  require(min_profile_mm > 0 && min_profile_mm <= 15, "min_profile_mm", min_profile_mm, "must be in (0, 15]");
  require(profile_decades > 0 && profile_decades <= 12, "profile_decades", profile_decades,
          "must be in (0, 12]");
  require(min_optical_thickness >= 0 && min_optical_thickness <= 1e4, "min_optical_thickness",
          min_optical_thickness, "must be in [0, 1e4]");
  require(first_visible_mm >= 0 && first_visible_mm <= 10, "first_visible_mm", first_visible_mm,
          "must be in [0, 10]");
  require(fibre_diameter_mm > 0 && fibre_diameter_mm <= 10, "fibre_diameter_mm", fibre_diameter_mm,
          "must be in (0, 10]");
  dilution.validate();
}

std::vector<Recipe> DatabaseDesign::recipes() const {
  std::vector<Recipe> out;
  for (const auto& s : samples) {
    Recipe r;
    r.name = s.name;
    r.concentrations = s.concentrations;
    r.max_fraction = options.max_fraction;
    r.thickness_mm = options.thickness_mm;
    r.provenance = {{"database_design", {{"pigments", pigments_source}, {"dilution_set", s.dilution_set}}}};
    out.push_back(std::move(r));
  }
  return out;
}

DatabaseDesign design_database(const fit::PigmentSet& s, const fit::ForwardModel& model,
                               const DesignOptions& o, const std::string& source) {
  o.validate();
  s.validate();
  model.validate();
  const int white = s.index("white");  // Error(kNotFound) naming it
  const int base = s.base_index();
  const Predictor predict(s, model, o);
  DatabaseDesign d;
  d.pigments_source = source;
  d.options = o;
  auto vec = [&](double cw, int p, double cp) {
    std::map<std::string, double> m;
    if (cw > 0) m[s.components[white]] = cw;
    if (p >= 0) m[s.components[p]] = cp;
    return s.concentration_vector(m);
  };
  auto thick_enough = [&](const std::vector<double>& c) {
    return predict.min_optical_thickness(predict(c)) >= o.min_optical_thickness;
  };
  auto long_enough = [&](const std::vector<double>& c) {
    return predict.profile_length_mm(predict(c)) >= o.min_profile_mm;
  };
  auto unmeetable = [&](const std::string& pigment, const std::string& why) {
    throw Error(ErrorCode::kInvalidArgument, "database design: dilution set '" + pigment +
                                                 "' at thickness_mm = " + num(o.thickness_mm) + ": " + why);
  };
  auto add_sample = [&](const std::string& set, const std::string& name, double cw, int p, double cp,
                        const Appearance* reference) {
    const auto c = vec(cw, p, cp);
    const Appearance a = predict(c);
    DesignSample ds;
    ds.name = name;
    ds.dilution_set = set;
    if (cw > 0) ds.concentrations[s.components[white]] = cw;
    if (p >= 0) ds.concentrations[s.components[p]] = cp;
    ds.min_optical_thickness = predict.min_optical_thickness(a);
    ds.profile_length_mm = predict.profile_length_mm(a);
    ds.distance_from_white = reference ? predict.distance(a, *reference) : 0.0;
    d.samples.push_back(std::move(ds));
  };

  // White alone: from the fraction that makes the sample optically thick enough (never below the
  // colours' 0.05 %), white_span times up, capped by the profile rule and the master batch.
  {
    DesignSet ws;
    ws.pigment = s.components[white];
    // The weighing plan (§3.8, dilution.h) lets a pigment's dilutions take at most half of the
    // pre-catalyst mix: n pigments at most master / (2 n) each, of the cured sample ratio/(ratio+1) of that.
    const double mix_share = o.dilution.catalyst_ratio / (o.dilution.catalyst_ratio + 1);
    const double cap = std::min(o.max_fraction, o.dilution.master_fraction * mix_share / 2);
    if (!thick_enough(vec(cap, -1, 0))) {
      std::size_t band = 0;
      const double tau = predict.min_optical_thickness(predict(vec(cap, -1, 0)), &band);
      unmeetable(ws.pigment, "even " + percent(cap) + " white gives an optical thickness of " + num(tau) +
                                 " at " + num(s.band_centres_nm[band]) +
                                 " nm, below min_optical_thickness = " + num(o.min_optical_thickness) +
                                 "; thicker samples are needed");
    }
    double lo = o.white_fraction;
    ws.lowest_reason = "the colours' white fraction";
    if (!thick_enough(vec(lo, -1, 0))) {
      lo = boundary(lo, cap, true, [&](double cw) { return thick_enough(vec(cw, -1, 0)); });
      ws.lowest_reason = "optical thickness >= " + num(o.min_optical_thickness);
    }
    double hi = std::min(cap, lo * o.white_span);
    ws.highest_reason = "white_span x lowest";
    if (!long_enough(vec(lo, -1, 0)))
      unmeetable(ws.pigment, "the profile of " + percent(lo) +
                                 " white is shorter than min_profile_mm = " + num(o.min_profile_mm));
    if (!long_enough(vec(hi, -1, 0))) {
      hi = boundary(lo, hi, false, [&](double cw) { return long_enough(vec(cw, -1, 0)); });
      ws.highest_reason = "profile >= " + num(o.min_profile_mm) + " mm";
    }
    ws.lowest = lo;
    ws.highest = hi;
    const auto levels = geometric_levels(lo, hi, o.white_levels);
    for (int k = 0; k < static_cast<int>(levels.size()); ++k)
      add_sample(ws.pigment, level_name(ws.pigment, k), levels[k], -1, 0, nullptr);
    d.sets.push_back(ws);
  }

  // Colour sets, each with white at white_fraction (§3.5.1).
  const Appearance white_alone = predict(vec(o.white_fraction, -1, 0));
  std::set<int> used;
  for (const auto& name : o.use) used.insert(s.index(name));  // Error(kNotFound) naming an unknown one
  for (int p = 0; p < static_cast<int>(s.components.size()); ++p) {
    if (p == white || p == base || (!used.empty() && !used.count(p))) continue;
    DesignSet cs;
    cs.pigment = s.components[p];
    const double cw = o.white_fraction,
                 cap = std::min(o.max_fraction - cw, o.dilution.master_fraction * o.dilution.catalyst_ratio /
                                                         (o.dilution.catalyst_ratio + 1) / 4);
    auto distinct = [&](double cp) {
      return predict.distance(predict(vec(cw, p, cp)), white_alone) >= o.min_distance;
    };
    if (!distinct(cap))
      unmeetable(cs.pigment, "even " + percent(cap) +
                                 " differs from white alone by less than min_distance = " +
                                 num(o.min_distance) + " (sum of F, eq. 3.7)");
    const double lo = boundary(1e-10, cap, true, distinct);
    cs.lowest_reason = "sum of F from white alone >= " + num(o.min_distance);
    if (!long_enough(vec(cw, p, lo)))
      unmeetable(cs.pigment,
                 "the lowest distinguishable level, " + percent(lo) +
                     ", already shortens the profile below min_profile_mm = " + num(o.min_profile_mm) +
                     " (no level is both distinguishable from white and measurable)");
    double hi = cap;
    cs.highest_reason = "the weighing plan's limit (master batch / 4)";
    if (!long_enough(vec(cw, p, cap))) {
      hi = boundary(lo, cap, false, [&](double cp) { return long_enough(vec(cw, p, cp)); });
      cs.highest_reason = "profile >= " + num(o.min_profile_mm) + " mm";
    }
    if (!thick_enough(vec(cw, p, lo))) {
      std::size_t band = 0;
      const double tau = predict.min_optical_thickness(predict(vec(cw, p, lo)), &band);
      const double need = o.thickness_mm * o.min_optical_thickness / tau;
      unmeetable(cs.pigment, "its lowest level (" + percent(lo) + ") has an optical thickness of " +
                                 num(tau) + " at " + num(s.band_centres_nm[band]) +
                                 " nm, below min_optical_thickness = " + num(o.min_optical_thickness) +
                                 "; samples of >= " + num(need) + " mm are needed");
    }
    cs.lowest = lo;
    cs.highest = hi;
    const auto levels = geometric_levels(lo, hi, o.levels);
    for (int k = 0; k < static_cast<int>(levels.size()); ++k)
      add_sample(cs.pigment, level_name(cs.pigment, k), cw, p, levels[k], &white_alone);
    d.sets.push_back(cs);
  }
  d.plan = plan_dilutions(d.recipes(), o.dilution);
  return d;
}

fit::PigmentSet estimate_from_pilots(const Database& pilots, const fit::ForwardModel& model,
                                     const fit::PigmentSet* nominal) {
  pilots.validate();
  const auto C = pilots.concentration_matrix();
  fit::PigmentSet s;
  s.components = pilots.components;
  s.base = pilots.base;
  s.band_centres_nm = pilots.samples.front().measurement.band_centres_nm();
  const std::size_t np = s.components.size(), nb = s.band_centres_nm.size();
  s.sigma_s_per_mm.assign(np, std::vector<double>(nb, 0.0));
  s.sigma_a_per_mm.assign(np, std::vector<double>(nb, 0.0));
  const int base = pilots.component_index(pilots.base);
  const int white = pilots.component_index("white");
  if (nominal) {
    check_band_centres(nominal->band_centres_nm, "the nominal pigment set", s.band_centres_nm, "the pilots");
    const int nb_idx = nominal->index(nominal->base);
    s.sigma_s_per_mm[base] = nominal->sigma_s_per_mm[nb_idx];
    s.sigma_a_per_mm[base] = nominal->sigma_a_per_mm[nb_idx];
  }
  std::vector<fit::MaterialFit> fits;
  for (const auto& sample : pilots.samples) fits.push_back(fit::fit_material(model, sample.measurement, {}));
  // White first (white-only pilots), then each colour given white and base.
  auto solve = [&](int p, bool white_only) {
    for (std::size_t b = 0; b < nb; ++b) {
      double css = 0, cs_s = 0, cs_a = 0;
      for (std::size_t m = 0; m < pilots.samples.size(); ++m) {
        bool own = C[m][p] > 0;
        for (std::size_t q = 0; q < np; ++q)
          if (static_cast<int>(q) != p && static_cast<int>(q) != base && C[m][q] > 0 &&
              (white_only || static_cast<int>(q) != white))
            own = false;
        if (!own) continue;
        double rs = fits[m].bands[b].sigma_s_per_mm(), ra = fits[m].bands[b].sigma_a_per_mm();
        for (std::size_t q = 0; q < np; ++q) {
          if (static_cast<int>(q) == p) continue;
          rs -= C[m][q] * s.sigma_s_per_mm[q][b];
          ra -= C[m][q] * s.sigma_a_per_mm[q][b];
        }
        css += C[m][p] * C[m][p];
        cs_s += C[m][p] * rs;
        cs_a += C[m][p] * ra;
      }
      if (!(css > 0))
        throw Error(ErrorCode::kInvalidArgument, "pilots: no pilot sample of '" + s.components[p] + "'" +
                                                     (white_only ? " alone" : " (with white only)") +
                                                     ": the design needs one or two per pigment");
      s.sigma_s_per_mm[p][b] = std::max(0.0, cs_s / css);  // least squares of c_p Σ_p = residual
      s.sigma_a_per_mm[p][b] = std::max(0.0, cs_a / css);
    }
  };
  solve(white, true);
  for (int p = 0; p < static_cast<int>(np); ++p)
    if (p != white && p != base) solve(p, false);
  s.diagnostics = {
      {"source", "estimated from " + std::to_string(pilots.samples.size()) +
                     " pilot measurements (single-material fits, §3.5.2; linear in c, eq. 3.13)"}};
  s.validate();
  return s;
}

nlohmann::json to_json(const DatabaseDesign& d) {
  nlohmann::json sets = nlohmann::json::array(), samples = nlohmann::json::array();
  for (const auto& s : d.sets)
    sets.push_back({{"pigment", s.pigment},
                    {"lowest", s.lowest},
                    {"highest", s.highest},
                    {"lowest_reason", s.lowest_reason},
                    {"highest_reason", s.highest_reason}});
  for (const auto& s : d.samples)
    samples.push_back({{"name", s.name},
                       {"dilution_set", s.dilution_set},
                       {"concentrations", s.concentrations},
                       {"predicted",
                        {{"min_optical_thickness", s.min_optical_thickness},
                         {"profile_length_mm", s.profile_length_mm},
                         {"distance_from_white", s.distance_from_white}}}});
  nlohmann::json plan;
  to_json(plan, d.plan);
  const auto& o = d.options;
  return {{"format", "appfab.database_design"},
          {"version", kDatabaseDesignFormatVersion},
          {"pigments", d.pigments_source},
          {"thickness_mm", o.thickness_mm},
          {"rules",
           {{"white_fraction", o.white_fraction},
            {"min_distance", o.min_distance},
            {"min_profile_mm", o.min_profile_mm},
            {"profile_decades", o.profile_decades},
            {"min_optical_thickness", o.min_optical_thickness},
            {"max_fraction", o.max_fraction},
            {"white_span", o.white_span}}},
          {"sets", sets},
          {"samples", samples},
          {"dilution_plan", plan}};
}

std::vector<DesignSample> read_design_samples(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  const JsonField root(doc, path);
  check_header(root, "appfab.database_design", kDatabaseDesignFormatVersion);
  std::vector<DesignSample> out;
  const JsonField samples = root["samples"];
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const JsonField js = samples[i];
    DesignSample s;
    s.name = js["name"].text();
    s.dilution_set = js.text_or("dilution_set", "");
    const JsonField conc = js["concentrations"];
    if (!conc.json().is_object()) conc.fail("must be an object {pigment: fraction}");
    for (auto it = conc.json().begin(); it != conc.json().end(); ++it) {
      const double v = conc[it.key()].number();
      if (!(v >= 0 && v <= 1)) conc[it.key()].fail(num(v) + ": must be in [0, 1]");
      s.concentrations[it.key()] = v;
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) samples.fail("must hold at least one sample");
  return out;
}

Database build_database(const std::vector<DesignSample>& design, const std::vector<Measurement>& ms,
                        const std::vector<std::string>& what) {
  require(!ms.empty(), "measurements", 0, "build needs at least one measurement");
  Database db;
  std::set<std::string> pigments;
  for (const auto& s : design)
    for (const auto& [p, v] : s.concentrations) pigments.insert(p);
  pigments.erase("base");
  db.components.assign(pigments.begin(), pigments.end());
  db.components.push_back("base");
  std::set<std::string> used;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    const auto row =
        std::find_if(design.begin(), design.end(), [&](const DesignSample& d) { return d.name == m.sample; });
    if (row == design.end())
      throw Error(ErrorCode::kInvalidArgument,
                  what[i] + ": sample '" + m.sample + "' is not one of the concentrations file's samples");
    if (!used.insert(m.sample).second)
      throw Error(ErrorCode::kInvalidArgument, what[i] + ": sample '" + m.sample + "' is measured twice");
    if (!db.samples.empty()) {
      check_band_centres(db.samples.front().measurement.band_centres_nm(), "the first measurement",
                         m.band_centres_nm(), what[i]);
      if (std::abs(db.samples.front().measurement.eta - m.eta) > 1e-6)
        throw Error(ErrorCode::kInvalidArgument, what[i] + ": eta = " + num(m.eta) +
                                                     " differs from the first's " +
                                                     num(db.samples.front().measurement.eta));
    }
    DatabaseSample s;
    s.name = row->name;
    s.dilution_set = row->dilution_set;
    s.concentrations = row->concentrations;
    s.measurement = m;
    db.samples.push_back(std::move(s));
  }
  db.provenance = {{"built_by", "appfab database build"}, {"samples", ms.size()}};
  db.validate();
  return db;
}

Database add_sample(const Database& db, const Measurement& m, const Recipe& r, const std::string& mwhat,
                    const std::string& rwhat) {
  db.validate();
  r.validate();
  m.validate();
  for (const auto& [p, v] : r.concentrations)
    if (std::find(db.components.begin(), db.components.end(), p) == db.components.end() || p == db.base) {
      std::string known;
      for (const auto& c : db.components)
        if (c != db.base) known += (known.empty() ? "" : ", ") + c;
      throw Error(ErrorCode::kInvalidArgument, rwhat + ": concentrations." + p +
                                                   ": unknown pigment; the database's pigments are " + known);
    }
  const Measurement& first = db.samples.front().measurement;
  check_band_centres(first.band_centres_nm(), "the database", m.band_centres_nm(), mwhat);
  if (std::abs(first.eta - m.eta) > 1e-6)
    throw Error(ErrorCode::kInvalidArgument,
                mwhat + ": eta = " + num(m.eta) + " but the database's samples have " + num(first.eta));
  for (const auto& s : db.samples)
    if (s.name == m.sample)
      throw Error(
          ErrorCode::kInvalidArgument,
          mwhat + ": sample '" + m.sample + "' is already in the database (rename the measurement's sample)");
  Database out = db;
  DatabaseSample s;
  s.name = m.sample;
  s.dilution_set = "replica";
  s.concentrations = r.concentrations;
  s.measurement = m;
  nlohmann::json rj;
  to_json(rj, r);
  s.measurement.provenance["database_add"] = {{"recipe", rwhat},
                                              {"recipe_name", r.name},
                                              {"concentrations", r.concentrations},
                                              {"recipe_provenance", r.provenance}};
  out.samples.push_back(std::move(s));
  out.validate();
  return out;
}

}  // namespace appfab::recipe
