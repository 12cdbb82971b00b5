// Reading a triangle mesh (STL, binary or ASCII, and OBJ) for the scene export (docs/export.md).
//
// Contract
//   read_mesh(path): the file through the input guard (io/atomic_file.h read_file: a regular file
//   of at most 1 GiB), parsed by CGAL's polygon-soup readers (CGAL::IO::read_STL / read_OBJ) by the
//   extension (.stl, .obj; case-insensitive); polygons of more than three vertices are split into a
//   fan of triangles, in their winding order. Vertices in the file's units (mm for appfab's lens.stl
//   and lens.obj). Errors: Error(kIo) for a file that cannot be read, Error(kUnsupported) for another
//   extension, Error(kFormat) naming the file for a malformed mesh, one without triangles, a
//   non-finite coordinate or an index out of range.
#pragma once

#include <string>

#include "appfab/mesh/solid.h"

namespace appfab::mesh {

Solid read_mesh(const std::string& path);

}  // namespace appfab::mesh
