// Design surfaces for the CAM: a height field z(x, y) in the model's own frame (mm).
//
// Contract
//   load_surface(path) accepts
//     - a lens directory's lens.json ("heightmap": path relative to the JSON, an EXR height map),
//     - an EXR height map (appfab/io/heightmap.h),
//     - an STL file (binary or ASCII), which must be a closed, edge-manifold triangle mesh; it is
//       rasterised to a height map of pixel stl_pixel_mm on a grid centred on the mesh's x-y
//       extent, ceil(extent / pixel - 0.001) samples a side (the map covers the extent; every
//       sample centre lies inside it, the outer ones at most half a pixel in from its edges): the
//       top surface z(x, y) is the highest triangle over each sample centre (samples not covered by
//       any triangle, only where the footprint is not a rectangle, take the mesh's lowest z, the
//       base).
//   The kind is chosen by the file name (".json", ".exr", ".stl", case-insensitive).
//   rasterise_stl exposes the STL path for tests.
//   Errors: Error(kIo) unreadable file; Error(kFormat) for an empty STL, a truncated one, an open
//   or non-manifold mesh (naming an offending edge), a lens.json without "heightmap"; the
//   errors of read_heightmap. Error(kInvalidArgument) for stl_pixel_mm <= 0.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "appfab/io/heightmap.h"

namespace appfab::cam {

struct Surface {
  HeightMap map;
  std::string source;  // the file it came from
};

// lens.json surfaces (a triangulated height field whose vertices are the EXR's samples) are
// refined (refine_triangulated) to lens_pixel_mm or finer when coarser; EXR inputs are used as
// they are.
// The height-map pixel an STL is rasterised to and a lens.json surface refined to by default (mm).
inline constexpr double kDefaultSurfacePixelMm = 0.05;
Surface load_surface(const std::string& path, double stl_pixel_mm = kDefaultSurfacePixelMm,
                     double lens_pixel_mm = kDefaultSurfacePixelMm);

// The piecewise-linear surface through a height map's samples, each cell split into two triangles
// by the diagonal from sample (i, j+1) to (i+1, j) (the lens surface's triangles, lens/surface.h),
// sampled n times finer: ((nx-1)·n + 1) × ((ny-1)·n + 1) samples at pixel/n, every original sample
// kept (fine sample n·i is coarse sample i). Error(kInvalidArgument) for n < 1 or a map under 2 × 2.
HeightMap refine_triangulated(const HeightMap& map, int n);

struct Triangle {
  std::array<std::array<double, 3>, 3> v;
};
std::vector<Triangle> read_stl(const std::string& path);
// Throws Error(kFormat) unless every edge is shared by exactly two triangles, with opposite
// orientation; `what` names the mesh in the message.
void check_manifold(const std::vector<Triangle>& tris, const std::string& what);
HeightMap rasterise_stl(const std::vector<Triangle>& tris, double pixel_mm);

// Synthetic test surfaces with known geometry, size_mm square at pixel_mm, base at z = 1 mm:
//   "flat"  z = 2;
//   "mesa"  a square plateau (z = 3, 30 % of the size) with 70-degree walls down to z = 1
//           (steep walls a 30-degree V-bit still reaches: its flank stands at 75 degrees);
//   "dome"  a sphere of radius 2·size, its pole at z = 3.
// Errors: Error(kInvalidArgument) for an unknown kind or non-positive sizes.
HeightMap test_surface(const std::string& kind, double size_mm, double pixel_mm);

// The samples of `map`'s grid whose centres lie in the window [x0, x1] × [y0, y1] (model frame, mm),
// same pixel and frame (a test piece of a design: a corner of a lens cut first); where the window
// runs past the map its samples take the map's lowest height (the floor around the design), so a
// window over the lens's edge keeps the wall down to the floor. Error(kInvalidArgument) naming the
// window when it is inverted, not finite or holds no sample of the map.
HeightMap crop_surface(const HeightMap& map, double x0_mm, double y0_mm, double x1_mm, double y1_mm);

}  // namespace appfab::cam
