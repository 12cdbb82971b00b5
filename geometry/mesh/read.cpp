// read_mesh (appfab/mesh/read.h): CGAL's STL and OBJ polygon-soup readers behind the input guard.
#include "appfab/mesh/read.h"

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

namespace appfab::mesh {

Solid read_mesh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".stl" && ext != ".obj")
    throw Error(ErrorCode::kUnsupported,
                "'" + path + "': a mesh is read from .stl or .obj, not '" + ext + "'");
  const std::string bytes = read_file(path);
  std::istringstream in(bytes, std::ios::in | std::ios::binary);
  std::vector<CGAL::Simple_cartesian<double>::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  if (ext == ".stl") {
    std::vector<std::array<std::size_t, 3>> tris;
    ok = CGAL::IO::read_STL(in, points, tris, CGAL::parameters::verbose(false));
    for (const auto& t : tris) polygons.push_back({t[0], t[1], t[2]});
  } else {
    ok = CGAL::IO::read_OBJ(in, points, polygons, CGAL::parameters::verbose(false));
  }
  if (!ok) throw Error(ErrorCode::kFormat, "'" + path + "': not a readable " + ext.substr(1) + " mesh");
  Solid s;
  for (const auto& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw Error(ErrorCode::kFormat, "'" + path + "': a vertex has a non-finite coordinate");
    s.vertices.push_back({p.x(), p.y(), p.z()});
  }
  for (const auto& poly : polygons) {
    for (std::size_t i : poly)
      if (i >= points.size())
        throw Error(ErrorCode::kFormat, "'" + path + "': a face's vertex index is out of range");
    for (std::size_t k = 1; k + 1 < poly.size(); ++k)  // fan
      s.faces.push_back({static_cast<std::uint32_t>(poly[0]), static_cast<std::uint32_t>(poly[k]),
                         static_cast<std::uint32_t>(poly[k + 1])});
  }
  if (s.faces.empty()) throw Error(ErrorCode::kFormat, "'" + path + "': the mesh has no triangles");
  return s;
}

}  // namespace appfab::mesh
