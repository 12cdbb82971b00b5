// Synthetic measurements by Monte Carlo and the §3.5.1 database layout (spec §3.9.1).
#include "appfab/fit/synthetic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "appfab/core/blocks.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/rho_table.h"

namespace appfab::fit {

void SynthOptions::validate() const {
  require(photons >= 1000 && photons <= optics::kMaxMcPhotons,
          "photons = " + std::to_string(photons) +
              ": must be in [1000, 1e10] (the Monte Carlo limit, optics/mc.h)");
  require(threads >= 0 && threads <= 1024, "threads", threads, "must be in [0, 1024] (0 = all)");
  require(std::isfinite(source_radius_mm) && source_radius_mm > 0, "source_radius_mm", source_radius_mm,
          "must be > 0");
  require(std::isfinite(r_min_mm) && r_min_mm >= 0, "r_min_mm", r_min_mm, "must be >= 0");
  require(std::isfinite(r_max_mm) && r_max_mm > r_min_mm + 1.0, "r_max_mm", r_max_mm,
          "must exceed r_min_mm by more than 1 mm");
  require(bin_mm > 0 && bin_mm <= (r_max_mm - r_min_mm) / 8, "bin_mm", bin_mm,
          "must be in (0, (r_max − r_min)/8]");
  // The Monte Carlo tallies r_max / bin annuli (optics::McOptions: at most 100000).
  char bin[32];
  std::snprintf(bin, sizeof bin, "%g", bin_mm);
  require(r_max_mm / bin_mm <= 100000, "r_max_mm", r_max_mm,
          std::string("must be at most 100000 profile bins of bin_mm = ") + bin +
              " mm (the Monte Carlo's limit)");
  require(profile_noise >= 0 && profile_noise < 1, "profile_noise", profile_noise, "must be in [0, 1)");
  require(rho_noise >= 0 && rho_noise < 0.1, "rho_noise", rho_noise, "must be in [0, 0.1)");
  require(eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
}

Measurement synthesize(const PigmentSet& pigments, const std::vector<double>& c, double thickness_mm,
                       const std::string& sample, const SynthOptions& o) {
  o.validate();
  pigments.validate();
  require(c.size() == pigments.components.size(),
          "synthesize: concentration vector length differs from components");
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0 (or infinity)");
  Measurement m;
  m.sample = sample;
  m.thickness_mm = thickness_mm;
  m.eta = o.eta;
  m.fibre_diameter_mm = 2 * o.source_radius_mm;  // the disk the MC lights (fit/forward.h models it)
  std::mt19937_64 noise_rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int bins = static_cast<int>(std::ceil(o.r_max_mm / o.bin_mm));
  for (std::size_t b = 0; b < pigments.num_bands(); ++b) {
    const MixedParameters mp = pigments.mix(c, b);
    optics::McSlab slab;
    slab.layers = {optics::McLayer{mp.albedo(), mp.sigma_t_per_mm(), 0.0, o.eta, thickness_mm}};
    optics::McSource src;
    src.kind = optics::McSource::kDisk;
    src.disk_radius_mm = o.source_radius_mm;
    optics::McOptions mo;
    mo.photons = o.photons;
    mo.seed = o.seed * 1000003ULL + b;
    mo.threads = o.threads;
    mo.r_max_mm = bins * o.bin_mm;
    mo.r_bins = bins;
    const optics::McResult r = optics::run_mc(slab, src, mo);
    BandMeasurement bm;
    bm.centre_nm = pigments.band_centres_nm[b];
    const double entered = 1.0 - r.specular_reflectance;
    // The ρ table's convention (optics/rho_table.h): scattered light escaping per entering power,
    // divided by the hemispherical exit transmittance 1 − 2C1(1/η).
    const double norm = entered * optics::rho_exit_normalization(o.eta);
    const double rho = (r.diffuse_reflectance - r.unscattered_reflectance) / norm;
    const double rho_mc_sigma = r.diffuse_reflectance_stderr / norm;
    bm.rho_sigma = std::sqrt(rho_mc_sigma * rho_mc_sigma + o.rho_noise * o.rho_noise);
    bm.rho = std::max(0.0, rho + o.rho_noise * normal(noise_rng));
    for (std::size_t i = 0; i < r.r_mm.size(); ++i) {
      if (r.r_mm[i] < o.r_min_mm) continue;
      const double v = r.R_per_mm2[i];
      const double s =
          std::sqrt(r.R_stderr[i] * r.R_stderr[i] + (o.profile_noise * v) * (o.profile_noise * v));
      bm.r_mm.push_back(r.r_mm[i]);
      bm.profile.push_back(v + o.profile_noise * v * normal(noise_rng));
      bm.profile_sigma.push_back(s);
    }
    m.bands.push_back(std::move(bm));
  }
  nlohmann::json conc = nlohmann::json::object();
  for (std::size_t p = 0; p < c.size(); ++p) conc[pigments.components[p]] = c[p];
  m.provenance = {{"synthetic",
                   {{"generator", "appfab fit::synthesize (optics::run_mc, disk source, g = 0)"},
                    {"photons_per_band", o.photons},
                    {"seed", o.seed},
                    {"source_radius_mm", o.source_radius_mm},
                    {"profile_noise", o.profile_noise},
                    {"rho_noise", o.rho_noise},
                    {"concentrations", conc}}}};
  m.validate();
  return m;
}

namespace {
double max_absorption(const PigmentSet& s, int p) {
  double a = 0;
  for (double v : s.sigma_a_per_mm[p]) a = std::max(a, v);
  return a;
}
}  // namespace

std::vector<DesignedSample> design_database(const PigmentSet& s) {
  const int white = s.index("white");
  const int base = s.base_index();
  std::vector<DesignedSample> out;
  // White-only dilution set (§3.5.1), six levels.
  for (double cw : {0.0005, 0.001, 0.0015, 0.002, 0.003, 0.004}) {
    DesignedSample d;
    d.name = "white-" + std::to_string(static_cast<int>(std::lround(cw * 1e5)));
    d.dilution_set = "white";
    d.concentrations = {{"white", cw}};
    out.push_back(d);
  }
  // Colour sets: each with white at 0.05 % (§3.5.1); three levels chosen so that the added
  // absorption (strongest band) is 0.005, 0.015 and 0.045 /mm, which keeps the profile of the
  // darkest sample measurable over several mm (the spec's "at least 3 mm") and the lightest distinct
  // from white alone.
  for (std::size_t p = 0; p < s.components.size(); ++p) {
    if (static_cast<int>(p) == white || static_cast<int>(p) == base) continue;
    const double amax = max_absorption(s, static_cast<int>(p));
    int level = 0;
    for (double added : {0.005, 0.015, 0.045}) {
      const double cp = amax > 0 ? added / amax : added / 10.0;
      DesignedSample d;
      d.name = s.components[p] + "-" + std::to_string(++level);
      d.dilution_set = s.components[p];
      d.concentrations = {{"white", 0.0005}, {s.components[p], cp}};
      out.push_back(d);
    }
  }
  return out;
}

std::vector<DesignedSample> design_targets(const PigmentSet& s, int count, std::uint64_t seed) {
  require(count >= 1, "count", count, "must be >= 1");
  const int white = s.index("white");
  const int base = s.base_index();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<DesignedSample> out;
  for (int t = 0; t < count; ++t) {
    DesignedSample d;
    d.name = "target-" + std::to_string(t + 1);
    d.concentrations["white"] = 0.0008 + 0.0027 * u(rng);
    double budget = 0.03;  // total added absorption, /mm, inside the database's range
    for (std::size_t p = 0; p < s.components.size(); ++p) {
      if (static_cast<int>(p) == white || static_cast<int>(p) == base) continue;
      const bool use = u(rng) < 0.5;
      const double x = u(rng);
      if (!use) continue;
      const double amax = max_absorption(s, static_cast<int>(p));
      const double added = std::min(budget, 0.002 + 0.018 * x);
      budget -= added;
      if (added <= 0) continue;
      d.concentrations[s.components[p]] = amax > 0 ? added / amax : added / 10.0;
    }
    out.push_back(d);
  }
  return out;
}

Database synthesize_database(const PigmentSet& s, const std::vector<DesignedSample>& design,
                             double thickness_mm, const SynthOptions& o, const BlockExecutor* executor) {
  o.validate();
  Database db;
  db.components = s.components;
  db.base = s.base;
  Progress progress("synthesising database (MC)", design.size());
  // One block per sample, its measurement as JSON (nlohmann writes doubles so that they read back
  // exactly); a local run goes the same way, so both give the same database.
  const std::vector<std::string> measured =
      (executor ? *executor : local_executor())
          .run(
              design.size(), 1,
              [&](std::size_t i) {
                SynthOptions oi = o;
                oi.seed = o.seed * 7919ULL + i;
                const Measurement m = synthesize(s, s.concentration_vector(design[i].concentrations),
                                                 thickness_mm, design[i].name, oi);
                return nlohmann::json(m).dump();
              },
              &progress);
  for (std::size_t i = 0; i < design.size(); ++i) {
    DatabaseSample ds;
    ds.name = design[i].name;
    ds.dilution_set = design[i].dilution_set;
    ds.concentrations = design[i].concentrations;
    ds.measurement = nlohmann::json::parse(measured[i]).get<Measurement>();
    db.samples.push_back(std::move(ds));
  }
  progress.finish();
  db.provenance = {{"synthetic", {{"design", "spec §3.5.1 / §3.9.1"}, {"seed", o.seed}}}};
  db.validate();
  return db;
}

}  // namespace appfab::fit
