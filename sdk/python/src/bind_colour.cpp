// Colour (spec §3.7.1; sdk/color, docs/colour.md): CIELAB, sRGB, CIEDE2000 and the band ->
// spectrum reconstruction that colours a measurement's or a recipe's rho, as `appfab color` does.
#include "appfab/color/band_colorimeter.h"
#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/colorimetry.h"
#include "appfab/color/difference.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/color/srgb.h"
#include "appfab/recipe/color.h"
#include "bindings.h"

namespace appfab::python {
namespace {

std::array<double, 3> triple(const py::handle& h, const char* what) {
  const InArray a = InArray::ensure(h);
  if (!a || a.size() != 3)
    throw Error(ErrorCode::kInvalidArgument, std::string(what) + ": expected three numbers");
  return {a.data()[0], a.data()[1], a.data()[2]};
}
color::Xyz xyz_of(const py::handle& h, const char* what) {
  const auto t = triple(h, what);
  return {t[0], t[1], t[2]};
}
color::Lab lab_of(const py::handle& h, const char* what) {
  const auto t = triple(h, what);
  return {t[0], t[1], t[2]};
}
py::tuple tuple_of(const color::Xyz& x) { return py::make_tuple(x.X, x.Y, x.Z); }
py::tuple tuple_of(const color::Lab& x) { return py::make_tuple(x.L, x.a, x.b); }
py::tuple tuple_of(const color::Rgb& x) { return py::make_tuple(x.r, x.g, x.b); }
py::dict dict_of(const color::SrgbColour& c) {
  return py::dict(py::arg("linear") = tuple_of(c.linear), py::arg("encoded") = tuple_of(c.encoded),
                  py::arg("clipped") = c.clipped, py::arg("excess") = c.excess);
}

// The colour of band rho values (inside-to-inside rho of eq. 3.2/3.6 at eta) under an illuminant:
// Gaussian band responses of color::kDefaultBandFwhmNm at the band centres, the Munsell-trained
// reconstruction, then CIE XYZ — `appfab color measurement` without --geometry.
class Colorimeter {
 public:
  Colorimeter(const std::vector<double>& band_centres_nm, const std::string& illuminant, double eta)
      : illuminant_(illuminant),
        cm_(color::default_reconstructor(color::gaussian_band_responses(band_centres_nm)),
            color::illuminant(illuminant), recipe::RecipeColorModel::reflectance_per_rho(eta)) {}
  std::vector<double> values(InArray rho) const {
    return std::vector<double>(rho.data(), rho.data() + rho.size());  // the colorimeter checks the size
  }
  const color::BandColorimeter& cm() const { return cm_; }
  const std::string& illuminant() const { return illuminant_; }

 private:
  std::string illuminant_;
  color::BandColorimeter cm_;
};

}  // namespace

void bind_colour(py::module_& m) {
  m.def(
      "xyz_to_lab",
      [](py::handle xyz, py::handle white) {
        return tuple_of(color::xyz_to_lab(xyz_of(xyz, "xyz"), xyz_of(white, "white")));
      },
      py::arg("xyz"), py::arg("white"), "CIE 1976 L*a*b* of XYZ relative to a white (both Y = 100 scale)");
  m.def(
      "lab_to_xyz",
      [](py::handle lab, py::handle white) {
        return tuple_of(color::lab_to_xyz(lab_of(lab, "lab"), xyz_of(white, "white")));
      },
      py::arg("lab"), py::arg("white"));
  m.def(
      "ciede2000",
      [](py::handle a, py::handle b, double kL, double kC, double kH) {
        return color::ciede2000(lab_of(a, "lab1"), lab_of(b, "lab2"), kL, kC, kH);
      },
      py::arg("lab1"), py::arg("lab2"), py::arg("kL") = 1.0, py::arg("kC") = 1.0, py::arg("kH") = 1.0,
      "Delta E00 (CIE 142-2001; Sharma, Wu & Dalal 2005)");
  m.def(
      "delta_e_ab",
      [](py::handle a, py::handle b) { return color::delta_e_ab(lab_of(a, "lab1"), lab_of(b, "lab2")); },
      py::arg("lab1"), py::arg("lab2"));
  m.def("srgb_encode", py::vectorize(&color::srgb_encode), py::arg("linear"),
        "IEC 61966-2-1 transfer function");
  m.def("srgb_decode", py::vectorize(&color::srgb_decode), py::arg("encoded"));
  m.def(
      "xyz_to_srgb",
      [](py::handle xyz, py::object white) {
        return white.is_none() ? dict_of(color::xyz_to_srgb(xyz_of(xyz, "xyz")))
                               : dict_of(color::xyz_to_srgb(xyz_of(xyz, "xyz"), xyz_of(white, "white")));
      },
      py::arg("xyz"), py::arg("white") = py::none(),
      "sRGB of XYZ (Y = 100 scale), Bradford-adapted from `white` when given: linear, encoded, clipped, "
      "excess");
  m.def(
      "white_point",
      [](const std::string& name) { return tuple_of(color::white_point(color::illuminant(name))); },
      py::arg("illuminant"), "XYZ of an illuminant (D65, A, E, planck:<kelvin>), Y = 100");

  py::class_<Colorimeter>(
      m, "Colorimeter",
      "The colour of band rho values (§3.7.1), as `appfab color measurement`: Gaussian bands\n"
      "of 20 nm FWHM at the band centres, Munsell-trained reconstruction, CIE 1931 2°.")
      .def(py::init<const std::vector<double>&, const std::string&, double>(), py::arg("band_centres_nm"),
           py::arg("illuminant") = "D65", py::arg("eta") = 1.41)
      .def_property_readonly("illuminant", &Colorimeter::illuminant)
      .def_property_readonly("reflectance_per_rho",
                             [](const Colorimeter& c) { return c.cm().reflectance_per_value(); })
      .def_property_readonly("white", [](const Colorimeter& c) { return tuple_of(c.cm().white()); })
      .def_property_readonly("wavelengths_nm",
                             [](const Colorimeter& c) { return c.cm().reconstructor().wavelengths_nm(); })
      .def_property_readonly("condition_number",
                             [](const Colorimeter& c) { return c.cm().reconstructor().condition_number(); })
      .def(
          "xyz", [](const Colorimeter& c, InArray rho) { return tuple_of(c.cm().xyz(c.values(rho))); },
          py::arg("rho"))
      .def(
          "lab", [](const Colorimeter& c, InArray rho) { return tuple_of(c.cm().lab(c.values(rho))); },
          py::arg("rho"))
      .def(
          "srgb", [](const Colorimeter& c, InArray rho) { return dict_of(c.cm().srgb(c.values(rho))); },
          py::arg("rho"))
      .def(
          "spectrum",
          [](const Colorimeter& c, InArray rho) {
            const Eigen::VectorXd s = c.cm().spectrum(c.values(rho));
            return to_numpy(std::vector<double>(s.data(), s.data() + s.size()));
          },
          py::arg("rho"), "The reconstructed reflectance (seen from air) on wavelengths_nm");
}

}  // namespace appfab::python
