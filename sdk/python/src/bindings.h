// Shared helpers of the Python bindings (docs/python.md): JSON <-> Python objects, numpy views of
// std::vector storage, and keyword arguments applied to an options struct by name.
//
// Contract
//   to_python(json) / from_python(obj): through Python's json module (dicts, lists, numbers, strings,
//   None); a NaN or infinity becomes None as nlohmann writes it.
//   vector_view(v, owner): a 1-D float64 numpy array over v's storage (no copy) that keeps `owner`
//   (the Python object holding v) alive; writing to it writes v.
//   to_numpy(std::vector<double>&&): a numpy array that takes the vector over (no copy).
//   Kwargs<O>: a table of keyword -> setter; apply(function, kwargs, o) sets each field, and throws
//   appfab::Error(kInvalidArgument) naming the function and the keyword for an unknown keyword (with
//   the known ones listed) or a value of the wrong type. The options' own validate() runs in the
//   library call, as from the CLI.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "appfab/core/error.h"

namespace appfab::python {

namespace py = pybind11;

py::object to_python(const nlohmann::json& j);
nlohmann::json from_python(const py::handle& obj);

inline py::array_t<double> vector_view(std::vector<double>& v, py::handle owner) {
  return py::array_t<double>({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(double))},
                             v.data(), owner);
}

inline py::array_t<double> to_numpy(std::vector<double>&& v) {
  auto* heap = new std::vector<double>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(heap->size())},
                             {static_cast<py::ssize_t>(sizeof(double))}, heap->data(), owner);
}

// A contiguous float64 view of any array-like (no copy when it already is one).
using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <typename O>
class Kwargs {
 public:
  using Setter = std::function<void(O&, py::handle)>;
  Kwargs& field(const std::string& name, Setter s) {
    setters_[name] = std::move(s);
    return *this;
  }
  template <typename T>
  Kwargs& member(const std::string& name, T O::*m) {
    return field(name, [m](O& o, py::handle h) { o.*m = h.cast<T>(); });
  }
  bool has(const std::string& name) const { return setters_.count(name) > 0; }
  // Sets the fields named in kw; keywords in `skip` are left to the caller.
  void apply(const std::string& function, const py::kwargs& kw, O& o,
             const std::vector<std::string>& skip = {}) const {
    for (auto item : kw) {
      const std::string key = py::str(item.first);
      if (std::find(skip.begin(), skip.end(), key) != skip.end()) continue;
      const auto it = setters_.find(key);
      if (it == setters_.end()) {
        std::string known;
        for (const auto& [k, s] : setters_) known += (known.empty() ? "" : ", ") + k;
        for (const auto& k : skip) known += ", " + k;
        throw Error(ErrorCode::kInvalidArgument,
                    function + ": unknown keyword '" + key + "' (known: " + known + ")");
      }
      try {
        it->second(o, item.second);
      } catch (const py::cast_error&) {
        throw Error(ErrorCode::kInvalidArgument, function + ": keyword '" + key +
                                                     "' = " + std::string(py::repr(item.second)) +
                                                     ": not a value of the option's type");
      }
    }
  }

 private:
  std::map<std::string, Setter> setters_;
};

void bind_io(py::module_& m);
void bind_optics_fit(py::module_& m);
void bind_colour(py::module_& m);
void bind_geometry(py::module_& m);

}  // namespace appfab::python
