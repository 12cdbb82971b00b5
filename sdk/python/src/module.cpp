// The appfab Python extension module (appfab._appfab; docs/python.md): appfab::Error as
// appfab.Error, and the bindings of each part of the SDK.
#include "appfab/core/version.h"
#include "bindings.h"

namespace appfab::python {

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

nlohmann::json from_python(const py::handle& obj) {
  const std::string text = py::str(py::module_::import("json").attr("dumps")(obj));
  return nlohmann::json::parse(text);
}

}  // namespace appfab::python

PYBIND11_MODULE(_appfab, m) {
  namespace py = pybind11;
  using namespace appfab::python;
  m.doc() = "appfab: computational appearance fabrication (docs/python.md)";
  // appfab::Error -> appfab.Error (a RuntimeError) carrying the library's message.
  py::register_exception<appfab::Error>(m, "Error", PyExc_RuntimeError);
  m.attr("__version__") = appfab::version();
  m.attr("git_revision") = appfab::git_revision();
  bind_io(m);
  bind_optics_fit(m);
  bind_colour(m);
  bind_geometry(m);
}
