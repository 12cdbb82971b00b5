// Files: measurements, databases, recipes, pigment sets (appfab/io/measurement.h, fit/pigments.h,
// recipe/recipe.h) as Python objects; read_* / write_* through the library's readers and writers.
#include <pybind11/stl_bind.h>

#include "appfab/fit/pigments.h"
#include "appfab/io/measurement.h"
#include "appfab/io/png.h"
#include "appfab/recipe/recipe.h"
#include "bindings.h"

PYBIND11_MAKE_OPAQUE(std::vector<appfab::BandMeasurement>)
PYBIND11_MAKE_OPAQUE(std::vector<appfab::DatabaseSample>)

namespace appfab::python {
namespace {

// A numpy property over one of a band's vectors: reading gives a view (no copy), assigning copies in.
template <std::vector<double> BandMeasurement::*V>
void vector_property(py::class_<BandMeasurement>& c, const char* name, const char* doc) {
  c.def_property(
      name, [](py::object self) { return vector_view(self.cast<BandMeasurement&>().*V, self); },
      [](BandMeasurement& b, InArray a) {
        if (a.ndim() != 1) throw Error(ErrorCode::kInvalidArgument, "expected a 1-D array");
        b.*V = std::vector<double>(a.data(), a.data() + a.size());
      },
      doc);
}

template <typename T>
py::object json_of(const T& v) {
  nlohmann::json j;
  to_json(j, v);
  return to_python(j);
}

template <typename T>
T from_dict(const py::handle& d) {
  T v;
  from_json(from_python(d), v);
  return v;
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<BandMeasurement> band(m, "BandMeasurement",
                                   "One band of a measurement (appfab/io/measurement.h)");
  band.def(py::init<>())
      .def_readwrite("centre_nm", &BandMeasurement::centre_nm)
      .def_readwrite("rho", &BandMeasurement::rho, "diffuse reflectance of eq. 3.6 (inside-to-inside)")
      .def_readwrite("rho_sigma", &BandMeasurement::rho_sigma)
      .def_readwrite("fit_range_mm", &BandMeasurement::fit_range_mm);
  vector_property<&BandMeasurement::r_mm>(band, "r_mm", "radii of the profile samples, mm (a view)");
  vector_property<&BandMeasurement::profile>(band, "profile", "R_d(r), 1/mm^2 (a view)");
  vector_property<&BandMeasurement::profile_sigma>(band, "profile_sigma", "1 sigma of the profile (a view)");
  py::bind_vector<std::vector<BandMeasurement>>(m, "BandList");

  py::class_<Measurement>(m, "Measurement", "A calibrated measurement (docs/formats.md, appfab.measurement)")
      .def(py::init<>())
      .def_readwrite("sample", &Measurement::sample)
      .def_readwrite("thickness_mm", &Measurement::thickness_mm, "> 0, or inf (semi-infinite)")
      .def_readwrite("eta", &Measurement::eta)
      .def_readwrite("fibre_diameter_mm", &Measurement::fibre_diameter_mm)
      .def_readwrite("bands", &Measurement::bands, py::return_value_policy::reference_internal)
      .def_property(
          "provenance", [](const Measurement& x) { return to_python(x.provenance); },
          [](Measurement& x, py::object o) { x.provenance = from_python(o); })
      .def("band_centres_nm", &Measurement::band_centres_nm)
      .def("validate", &Measurement::validate)
      .def("to_dict", &json_of<Measurement>)
      .def_static("from_dict", &from_dict<Measurement>);
  m.def("read_measurement", &read_measurement, py::arg("path"));
  m.def("write_measurement", &write_measurement, py::arg("path"), py::arg("measurement"));

  py::class_<DatabaseSample>(m, "DatabaseSample")
      .def(py::init<>())
      .def_readwrite("name", &DatabaseSample::name)
      .def_readwrite("dilution_set", &DatabaseSample::dilution_set)
      .def_readwrite("concentrations", &DatabaseSample::concentrations)
      .def_readwrite("measurement", &DatabaseSample::measurement,
                     py::return_value_policy::reference_internal);
  py::bind_vector<std::vector<DatabaseSample>>(m, "SampleList");
  py::class_<Database>(m, "Database", "Samples of known concentrations (appfab.database)")
      .def(py::init<>())
      .def_readwrite("components", &Database::components)
      .def_readwrite("base", &Database::base)
      .def_readwrite("samples", &Database::samples, py::return_value_policy::reference_internal)
      .def_property(
          "provenance", [](const Database& x) { return to_python(x.provenance); },
          [](Database& x, py::object o) { x.provenance = from_python(o); })
      .def(
          "concentration_matrix",
          [](const Database& d) {
            const auto c = d.concentration_matrix();
            py::array_t<double> a({c.size(), d.components.size()});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < c.size(); ++i)
              for (std::size_t j = 0; j < c[i].size(); ++j) w(i, j) = c[i][j];
            return a;
          },
          "C of eq. 3.11: samples x components")
      .def("validate", &Database::validate)
      .def("to_dict", &json_of<Database>)
      .def_static("from_dict", &from_dict<Database>);
  m.def("read_database", &read_database, py::arg("path"));
  m.def("write_database", &write_database, py::arg("path"), py::arg("database"));

  py::class_<recipe::Recipe>(m, "Recipe", "Pigment weight fractions of one sample (appfab.recipe)")
      .def(py::init<>())
      .def_readwrite("name", &recipe::Recipe::name)
      .def_readwrite("concentrations", &recipe::Recipe::concentrations)
      .def_readwrite("max_fraction", &recipe::Recipe::max_fraction)
      .def_readwrite("thickness_mm", &recipe::Recipe::thickness_mm)
      .def_property(
          "prediction", [](const recipe::Recipe& x) { return to_python(x.prediction); },
          [](recipe::Recipe& x, py::object o) { x.prediction = from_python(o); })
      .def_property(
          "provenance", [](const recipe::Recipe& x) { return to_python(x.provenance); },
          [](recipe::Recipe& x, py::object o) { x.provenance = from_python(o); })
      .def("validate", &recipe::Recipe::validate)
      .def("to_dict", &json_of<recipe::Recipe>)
      .def_static("from_dict", &from_dict<recipe::Recipe>);
  m.def("read_recipe", &recipe::read_recipe, py::arg("path"));
  m.def("write_recipe", &recipe::write_recipe, py::arg("path"), py::arg("recipe"));

  py::class_<fit::PigmentSet>(m, "PigmentSet", "Sigma of every pigment per band (appfab.pigments, §3.5.3)")
      .def(py::init<>())
      .def_readwrite("components", &fit::PigmentSet::components)
      .def_readwrite("base", &fit::PigmentSet::base)
      .def_readwrite("band_centres_nm", &fit::PigmentSet::band_centres_nm)
      .def_readwrite("sigma_s_per_mm", &fit::PigmentSet::sigma_s_per_mm, "[component][band]")
      .def_readwrite("sigma_a_per_mm", &fit::PigmentSet::sigma_a_per_mm, "[component][band]")
      .def("concentration_vector", &fit::PigmentSet::concentration_vector, py::arg("pigments"))
      .def(
          "mix",
          [](const fit::PigmentSet& p, const std::vector<double>& c, std::size_t b) {
            const fit::MixedParameters x = p.mix(c, b);
            return py::dict(py::arg("sigma_s_per_mm") = x.sigma_s_per_mm,
                            py::arg("sigma_a_per_mm") = x.sigma_a_per_mm,
                            py::arg("sigma_t_per_mm") = x.sigma_t_per_mm(), py::arg("albedo") = x.albedo());
          },
          py::arg("c"), py::arg("band"), "eq. 3.13: the mix of the concentration vector c in one band")
      .def("validate", &fit::PigmentSet::validate)
      .def("to_dict", &json_of<fit::PigmentSet>)
      .def_static("from_dict", &from_dict<fit::PigmentSet>);
  m.def("read_pigments", &fit::read_pigments, py::arg("path"));
  m.def("write_pigments", &fit::write_pigments, py::arg("path"), py::arg("pigments"));
  m.def("table_a3_pigments", &fit::table_a3_pigments, "The spec's Table A.3 synthetic pigments");

  m.def(
      "read_gray_png",
      [](const std::string& path) {
        ImageF g = to_gray(read_png(path));
        auto* heap = new std::vector<float>(std::move(g.data));
        py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<float>*>(p); });
        return py::array_t<float>({g.height, g.width}, heap->data(), owner);
      },
      py::arg("path"), "A PNG as a 2-D float32 gray image in [0, 1] (rows from the top)");
}

}  // namespace appfab::python
