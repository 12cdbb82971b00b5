// Forward models on numpy arrays (QD profile eq. 3.1, rho of eq. 3.2 and its inverse, Monte Carlo),
// the fitters (§3.5.2, §3.5.3), the recipe (§3.5.4) and the dilution plan (§3.8). Long calls release
// the GIL.
#include <cmath>
#include <limits>

#include "appfab/fit/global.h"
#include "appfab/fit/mixture.h"
#include "appfab/fit/single.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"
#include "appfab/recipe/dilution.h"
#include "bindings.h"

namespace appfab::python {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

py::array_t<double> qd_profile_py(double albedo, double sigma_t_per_mm, InArray r_mm, double eta,
                                  double thickness_mm, double source_radius_mm) {
  require(source_radius_mm >= 0, "source_radius_mm", source_radius_mm, "must be >= 0 (0: a pencil beam)");
  py::array_t<double> out(r_mm.request().shape);
  const std::span<const double> r(r_mm.data(), static_cast<std::size_t>(r_mm.size()));
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    const auto g = optics::qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm);
    if (source_radius_mm > 0)
      g.disk_profile(r, source_radius_mm, o);
    else
      g.profile(r, o);
  }
  return out;
}

Kwargs<optics::McLayer> layer_kwargs() {
  Kwargs<optics::McLayer> k;
  k.member("albedo", &optics::McLayer::albedo)
      .member("sigma_t_per_mm", &optics::McLayer::sigma_t_per_mm)
      .member("g", &optics::McLayer::g)
      .member("eta", &optics::McLayer::eta)
      .member("thickness_mm", &optics::McLayer::thickness_mm);
  return k;
}

struct McArgs {
  optics::McSlab slab{{}, 1.0, 1.0};
  optics::McSource source;
  optics::McOptions options;
};

py::dict run_mc_py(const py::kwargs& kw) {
  Kwargs<McArgs> k;
  const Kwargs<optics::McLayer> lk = layer_kwargs();
  k.field("layers",
          [&lk](McArgs& a, py::handle h) {
            for (py::handle item : h) {
              optics::McLayer layer;
              lk.apply("run_mc: layers[" + std::to_string(a.slab.layers.size()) + "]",
                       item.cast<py::kwargs>(), layer);
              a.slab.layers.push_back(layer);
            }
          })
      .field("eta_above", [](McArgs& a, py::handle h) { a.slab.eta_above = h.cast<double>(); })
      .field("eta_below", [](McArgs& a, py::handle h) { a.slab.eta_below = h.cast<double>(); })
      .field("source",
             [](McArgs& a, py::handle h) {
               const std::string s = h.cast<std::string>();
               if (s == "pencil")
                 a.source.kind = optics::McSource::kPencil;
               else if (s == "disk")
                 a.source.kind = optics::McSource::kDisk;
               else if (s == "inside")
                 a.source.kind = optics::McSource::kInside;
               else
                 throw Error(ErrorCode::kInvalidArgument,
                             "run_mc: source = '" + s + "': expected pencil, disk or inside");
             })
      .field("incidence_deg", [](McArgs& a, py::handle h) { a.source.incidence_deg = h.cast<double>(); })
      .field("disk_radius_mm", [](McArgs& a, py::handle h) { a.source.disk_radius_mm = h.cast<double>(); })
      .field("photons", [](McArgs& a, py::handle h) { a.options.photons = h.cast<std::uint64_t>(); })
      .field("seed", [](McArgs& a, py::handle h) { a.options.seed = h.cast<std::uint64_t>(); })
      .field("threads", [](McArgs& a, py::handle h) { a.options.threads = h.cast<int>(); })
      .field("r_max_mm", [](McArgs& a, py::handle h) { a.options.r_max_mm = h.cast<double>(); })
      .field("r_bins", [](McArgs& a, py::handle h) { a.options.r_bins = h.cast<int>(); });
  // One layer may be given by its fields directly: run_mc(albedo=0.9, sigma_t_per_mm=1, ...).
  McArgs a;
  optics::McLayer single;
  bool has_single = false;
  std::vector<std::string> layer_keys = {"albedo", "sigma_t_per_mm", "g", "eta", "thickness_mm"};
  py::kwargs layer_kw, rest;
  for (auto item : kw) {
    const std::string key = py::str(item.first);
    if (std::find(layer_keys.begin(), layer_keys.end(), key) != layer_keys.end()) {
      layer_kw[item.first] = item.second;
      has_single = true;
    } else {
      rest[item.first] = item.second;
    }
  }
  k.apply("run_mc", rest, a, layer_keys);
  if (has_single) {
    if (!a.slab.layers.empty())
      throw Error(ErrorCode::kInvalidArgument, "run_mc: give layers=[...] or one layer's fields, not both");
    single.thickness_mm = kInf;
    lk.apply("run_mc", layer_kw, single);
    a.slab.layers.push_back(single);
  }
  optics::McResult r;
  {
    py::gil_scoped_release release;  // other Python threads run while the photons are traced
    r = optics::run_mc(a.slab, a.source, a.options);
  }
  py::dict d;
  d["specular_reflectance"] = r.specular_reflectance;
  d["diffuse_reflectance"] = r.diffuse_reflectance;
  d["diffuse_reflectance_stderr"] = r.diffuse_reflectance_stderr;
  d["transmittance"] = r.transmittance;
  d["transmittance_stderr"] = r.transmittance_stderr;
  d["absorbed"] = r.absorbed;
  d["unscattered_reflectance"] = r.unscattered_reflectance;
  d["unscattered_transmittance"] = r.unscattered_transmittance;
  d["absorbed_per_layer"] = to_numpy(std::move(r.absorbed_per_layer));
  d["r_mm"] = to_numpy(std::move(r.r_mm));
  d["R_per_mm2"] = to_numpy(std::move(r.R_per_mm2));
  d["R_stderr"] = to_numpy(std::move(r.R_stderr));
  d["T_per_mm2"] = to_numpy(std::move(r.T_per_mm2));
  d["T_stderr"] = to_numpy(std::move(r.T_stderr));
  d["photons"] = r.photons;
  d["threads_used"] = r.threads_used;
  d["photons_per_second"] = r.photons_per_second;
  return d;
}

Kwargs<fit::SingleFitOptions> single_kwargs() {
  Kwargs<fit::SingleFitOptions> k;
  k.member("init_iterations", &fit::SingleFitOptions::init_iterations)
      .member("max_iterations", &fit::SingleFitOptions::max_iterations)
      .member("optimise", &fit::SingleFitOptions::optimise)
      .member("threads", &fit::SingleFitOptions::threads)
      .field("min_snr", [](fit::SingleFitOptions& o, py::handle h) { o.range.min_snr = h.cast<double>(); })
      .field("tolerance",
             [](fit::SingleFitOptions& o, py::handle h) { o.range.tolerance = h.cast<double>(); })
      .field("noise_k", [](fit::SingleFitOptions& o, py::handle h) { o.range.noise_k = h.cast<double>(); })
      .field("max_end_deviation",
             [](fit::SingleFitOptions& o, py::handle h) { o.range.max_end_deviation = h.cast<double>(); })
      .field("min_samples",
             [](fit::SingleFitOptions& o, py::handle h) { o.range.min_samples = h.cast<int>(); })
      .field("min_length_mm",
             [](fit::SingleFitOptions& o, py::handle h) { o.range.min_length_mm = h.cast<double>(); });
  return k;
}

// The forward model at a sample's index, with the rho weight of fit/forward.h.
fit::ForwardModel model_at(double eta, double rho_weight) {
  fit::ForwardModel model = fit::ForwardModel::at_eta(eta);
  model.rho_weight = rho_weight;
  return model;
}

fit::MaterialFit fit_material_py(const Measurement& m, double rho_weight, const py::kwargs& kw) {
  fit::SingleFitOptions o;
  single_kwargs().apply("fit_material", kw, o);
  const fit::ForwardModel model = model_at(m.eta, rho_weight);
  py::gil_scoped_release release;
  return fit::fit_material(model, m, o);
}

fit::PigmentSet fit_pigments_py(const Database& db, double rho_weight, const py::kwargs& kw) {
  fit::PigmentFitOptions o;
  Kwargs<fit::PigmentFitOptions> k;
  k.member("max_iterations", &fit::PigmentFitOptions::max_iterations)
      .member("staged", &fit::PigmentFitOptions::staged)
      .member("joint_refine", &fit::PigmentFitOptions::joint_refine)
      .member("use_confidence", &fit::PigmentFitOptions::use_confidence)
      .member("threads", &fit::PigmentFitOptions::threads);
  k.apply("fit_pigments", kw, o);
  require(!db.samples.empty(), "fit_pigments: the database has no samples");
  // One index for the database, as `appfab fit pigments` (prepare_database names a sample of another).
  const fit::ForwardModel model = model_at(db.samples.front().measurement.eta, rho_weight);
  py::gil_scoped_release release;
  fit::SingleFitOptions single;
  single.threads = o.threads;
  const fit::PreparedDatabase prepared = fit::prepare_database(model, db, single);
  return fit::fit_global_pigments(model, prepared, o);
}

// §3.5.4 as `appfab recipe` (global pigment parameters): the target's single-material fit, the
// linear initial guess and the optimised mixture.
recipe::Recipe recipe_py(const fit::PigmentSet& pigments, const Measurement& target, double rho_weight,
                         const py::kwargs& kw) {
  fit::MixtureOptions o;
  Kwargs<fit::MixtureOptions> k;
  k.member("max_fraction", &fit::MixtureOptions::max_fraction)
      .member("max_iterations", &fit::MixtureOptions::max_iterations)
      .member("threads", &fit::MixtureOptions::threads);
  k.apply("recipe", kw, o);
  const fit::ForwardModel model = model_at(target.eta, rho_weight);
  fit::MixtureResult lin, result;
  {
    py::gil_scoped_release release;
    const fit::MaterialFit tf = fit::fit_material(model, target, fit::SingleFitOptions{});
    const auto bt = fit::band_targets(target, tf);
    lin = fit::linear_mixture(model, pigments, tf, bt, o);
    result = fit::optimise_mixture(model, pigments, bt, lin.c, o);
  }
  recipe::Recipe r;
  r.name = target.sample;
  r.concentrations = result.recipe;
  r.max_fraction = o.max_fraction;
  r.thickness_mm = target.thickness_mm;
  r.prediction = {{"appearance_distance",
                   {{"total", result.total.total}, {"rho", result.total.rho}, {"shape", result.total.shape}}},
                  {"eta", target.eta},
                  {"linear_initial_guess", lin.recipe},
                  {"method", "global (spec §3.5.4)"},
                  {"rho_weight", rho_weight},
                  {"iterations", result.iterations},
                  {"termination", result.termination}};
  r.provenance = {{"python", "appfab.recipe"}};
  return r;
}

py::dict dilution_plan_py(const std::vector<recipe::Recipe>& recipes, const py::kwargs& kw) {
  recipe::DilutionOptions o;
  Kwargs<recipe::DilutionOptions> k;
  k.member("sample_g", &recipe::DilutionOptions::sample_g)
      .member("master_fraction", &recipe::DilutionOptions::master_fraction)
      .member("master_batch_g", &recipe::DilutionOptions::master_batch_g)
      .member("min_weighing_g", &recipe::DilutionOptions::min_weighing_g)
      .member("balance_g", &recipe::DilutionOptions::balance_g)
      .member("catalyst_ratio", &recipe::DilutionOptions::catalyst_ratio)
      .member("drop_fraction", &recipe::DilutionOptions::drop_fraction);
  k.apply("dilution_plan", kw, o);
  const recipe::DilutionPlan plan = recipe::plan_dilutions(recipes, o);
  nlohmann::json j;
  to_json(j, plan);
  py::dict d = to_python(j);
  d["text"] = plan.to_text();
  return d;
}

}  // namespace

void bind_optics_fit(py::module_& m) {
  m.def("qd_profile", &qd_profile_py, py::arg("albedo"), py::arg("sigma_t_per_mm"), py::arg("r_mm"),
        py::arg("eta") = 1.41, py::arg("thickness_mm") = kInf, py::arg("source_radius_mm") = 0.0,
        "R_d^QD(r) of eq. 3.1 in 1/mm^2 at the radii r_mm (any array shape; the result has its shape).\n"
        "Reduced albedo in (0, 1), reduced sigma_t in 1/mm; source_radius_mm > 0: a uniform disk source.");
  m.def("rho", py::vectorize([](double albedo, double optical_thickness, double eta) {
          return optics::RhoTable::for_eta(eta).rho(albedo, optical_thickness);
        }),
        py::arg("albedo"), py::arg("optical_thickness"), py::arg("eta") = 1.41,
        "rho of eq. 3.2 (inside-to-inside) from the table at eta; numpy arrays broadcast.");
  m.def("albedo_from_rho", py::vectorize([](double rho, double optical_thickness, double eta) {
          return optics::RhoTable::for_eta(eta).albedo_from_rho(rho, optical_thickness);
        }),
        py::arg("rho"), py::arg("optical_thickness"), py::arg("eta") = 1.41,
        "The albedo whose rho at this optical thickness is rho (the inverse of rho()).");
  m.def("rho_exit_normalization", &optics::rho_exit_normalization, py::arg("eta"),
        "1 - 2 C1(1/eta): rho = escaping reflectance / this (rho_table.h)");
  m.def("run_mc", &run_mc_py,
        "Monte Carlo transport (optics/mc.h). Keywords: layers=[{albedo, sigma_t_per_mm, g, eta, "
        "thickness_mm}]\n"
        "or one layer's fields directly (semi-infinite unless thickness_mm), eta_above, eta_below,\n"
        "source='pencil'|'disk'|'inside', incidence_deg, disk_radius_mm, photons, seed, threads, r_max_mm,\n"
        "r_bins. Releases the GIL while tracing.");

  py::class_<fit::Distance>(m, "Distance")
      .def_readonly("total", &fit::Distance::total)
      .def_readonly("rho", &fit::Distance::rho)
      .def_readonly("shape", &fit::Distance::shape);
  py::class_<fit::BandFit>(m, "BandFit")
      .def_readonly("centre_nm", &fit::BandFit::centre_nm)
      .def_readonly("albedo", &fit::BandFit::albedo)
      .def_readonly("sigma_t_per_mm", &fit::BandFit::sigma_t_per_mm)
      .def_property_readonly("sigma_s_per_mm", &fit::BandFit::sigma_s_per_mm)
      .def_property_readonly("sigma_a_per_mm", &fit::BandFit::sigma_a_per_mm)
      .def_readonly("initial_albedo", &fit::BandFit::initial_albedo)
      .def_readonly("initial_sigma_t_per_mm", &fit::BandFit::initial_sigma_t_per_mm)
      .def_readonly("albedo_sigma", &fit::BandFit::albedo_sigma)
      .def_readonly("sigma_t_sigma_per_mm", &fit::BandFit::sigma_t_sigma_per_mm)
      .def_readonly("residual", &fit::BandFit::residual)
      .def_readonly("range_mm", &fit::BandFit::range_mm)
      .def_readonly("range_found", &fit::BandFit::range_found)
      .def_readonly("iterations", &fit::BandFit::iterations)
      .def_readonly("termination", &fit::BandFit::termination);
  py::class_<fit::MaterialFit>(m, "MaterialFit")
      .def_readonly("sample", &fit::MaterialFit::sample)
      .def_readonly("thickness_mm", &fit::MaterialFit::thickness_mm)
      .def_readonly("bands", &fit::MaterialFit::bands);
  m.def("fit_material", &fit_material_py, py::arg("measurement"), py::kw_only(),
        py::arg("rho_weight") = fit::kDefaultRhoWeight,
        "alpha, sigma_t per band (§3.5.2), as `appfab fit material`. Keywords: SingleFitOptions\n"
        "(init_iterations, max_iterations, optimise, threads) and the fit range's (min_snr, tolerance,\n"
        "noise_k, max_end_deviation, min_samples, min_length_mm).");
  m.def("fit_pigments", &fit_pigments_py, py::arg("database"), py::kw_only(),
        py::arg("rho_weight") = fit::kDefaultRhoWeight,
        "Sigma of every pigment (§3.5.3), as `appfab fit pigments`. Keywords: PigmentFitOptions\n"
        "(max_iterations, staged, joint_refine, use_confidence, threads).");
  m.def("recipe", &recipe_py, py::arg("pigments"), py::arg("target"), py::kw_only(),
        py::arg("rho_weight") = fit::kDefaultRhoWeight,
        "The recipe for a target (§3.5.4, global parameters), as `appfab recipe`. Keywords:\n"
        "MixtureOptions (max_fraction, max_iterations, threads).");
  m.def("dilution_plan", &dilution_plan_py, py::arg("recipes"),
        "The §3.8 dilution plan (appfab.dilution_plan as a dict, plus 'text'), as `appfab dilution`.\n"
        "Keywords: DilutionOptions (sample_g, master_fraction, master_batch_g, min_weighing_g,\n"
        "balance_g, catalyst_ratio, drop_fraction).");
}

}  // namespace appfab::python
