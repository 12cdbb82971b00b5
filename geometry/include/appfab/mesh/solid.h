// Closed solids from height maps (a lens: refracting top, flat bottom, side walls), their checks
// (CGAL Polygon_mesh_processing) and writers (binary STL, OBJ).
//
// Contract
//   build_heightfield_solid(top): a triangle mesh in mm whose top is the height map's samples
//   (vertex at (x_mm(i), y_mm(j), z), each grid cell split along the diagonal from sample (i, j+1)
//   to (i+1, j) — the triangulation of lens/surface.h), whose bottom is the plane z = 0 (a fan
//   with the rim vertices and a coarse grid of interior vertices every 32 samples, so that no
//   bottom triangle spans more than 32 samples a direction; grids of fewer than 3 × 3 samples get a
//   fan from the centre) and whose four side walls join the rim to the bottom. Faces are oriented
//   counter-clockwise seen from outside. Requires every z > 0 and at least 2 × 2 samples
//   (Error(kInvalidArgument) naming the sample). check_solid: builds a CGAL Surface_mesh and reports closed,
//   outward orientation, self- intersection (exact predicates), volume (mm³) and whether it is a valid
//   polygon mesh (a non-finite coordinate or a non-manifold face makes it not valid). The self-intersection
//   test is CGAL's does_self_intersect run on xy tiles of about options.faces_per_tile faces, on
//   options.threads threads (0: all cores): exactly the whole-mesh answer (proof in check.cpp),
//   for any tile size and thread count.
//   require_valid_solid throws Error(kInternal) naming the failed check. Writers are atomic;
//   write_stl_binary translates by offset_mm (so that a printer's "positive octant" holds),
//   write_obj writes the mesh as is (1-based indices, 9 significant digits). check_solid runs the
//   self-intersection test on a second thread while orientation and volume run on the caller's. Errors:
//   Error(kIo) from the writers.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "appfab/io/heightmap.h"

namespace appfab::mesh {

struct Solid {
  std::vector<std::array<double, 3>> vertices;      // mm
  std::vector<std::array<std::uint32_t, 3>> faces;  // counter-clockwise from outside
};

struct SolidCheck {
  bool valid = false, closed = false, outward = false, self_intersecting = true;
  double volume_mm3 = 0;
  std::size_t vertices = 0, faces = 0;
  // Wall seconds: Surface_mesh construction, is_valid + is_closed, orientation + volume, and the
  // self-intersection test (the last two run concurrently).
  double seconds_build = 0, seconds_validity = 0, seconds_orientation_volume = 0,
         seconds_self_intersection = 0;
  bool ok() const { return valid && closed && outward && !self_intersecting && volume_mm3 > 0; }
};

Solid build_heightfield_solid(const HeightMap& top);
// The same on a rectilinear grid: sample (i, j) at (xs[i], ys[j]), z[j·nx + i]; xs and ys strictly
// increasing (Error(kInvalidArgument) otherwise).
Solid build_grid_solid(const std::vector<double>& xs, const std::vector<double>& ys,
                       const std::vector<float>& z);
// Signed volume by the divergence theorem (no CGAL), mm³.
double signed_volume_mm3(const Solid& solid);
struct CheckOptions {
  std::size_t faces_per_tile = 8192;  // self-intersection tiles (>= 1); only the speed depends on it
  int threads = 0;                    // 0: std::thread::hardware_concurrency()
  void validate() const;              // Error(kInvalidArgument) naming the field
};
SolidCheck check_solid(const Solid& solid, const CheckOptions& options = {});
void require_valid_solid(const SolidCheck& check, const std::string& what);

void write_stl_binary(const std::string& path, const Solid& solid, const std::array<double, 3>& offset_mm);
void write_obj(const std::string& path, const Solid& solid);
// The writers' bytes, without touching the disk (so that a caller can format them while the CGAL
// checks run and write them only once the checks pass). write_* = write_file_atomic(path, *_bytes).
std::string stl_binary_bytes(const Solid& solid, const std::array<double, 3>& offset_mm);
std::string obj_text(const Solid& solid);

}  // namespace appfab::mesh
