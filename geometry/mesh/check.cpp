// The only CGAL translation unit: Surface_mesh + Polygon_mesh_processing checks.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/mesh/solid.h"

namespace appfab::mesh {

void CheckOptions::validate() const {
  require(faces_per_tile >= 1, "faces_per_tile", faces_per_tile, "must be >= 1");
  require(threads >= 0, "threads", threads, "must be >= 0 (0: all cores)");
}

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

// The self-intersection test, split into xy tiles that CGAL checks one by one (sequentially each,
// several tiles at a time), with exactly the answer of one does_self_intersect over the whole mesh.
//
// Why it is the same test. does_self_intersect builds one box per face, the bounding box of its
// three points (exact here: EPICK points are doubles), reports a degenerate face at once, and runs
// the exact triangle tests only on pairs of faces whose closed boxes intersect; faces whose boxes
// are disjoint cannot intersect. The tiles are the closed cells of a k × k grid over the mesh's xy
// extent; a point's tile column is a(x) = clamp(floor((x − x0) / w), 0, k − 1), a non-decreasing
// function of x even in floating point (subtraction, division by w > 0, floor and clamp are all
// monotone), and likewise b(y). Face f goes to every tile (a, b) with a(xmin_f) ≤ a ≤ a(xmax_f)
// and b(ymin_f) ≤ b ≤ b(ymax_f). If the boxes of f and g intersect, pick a point p of the
// intersection: xmin_f ≤ p.x ≤ xmax_f gives a(xmin_f) ≤ a(p.x) ≤ a(xmax_f), the same for g and
// for y, so the tile (a(p.x), b(p.y)) holds both f and g, and CGAL's run on that tile tests the
// pair. Every face is in at least one tile, so a degenerate face is reported too. A tile's run
// tests only pairs that the whole-mesh run also tests (the same boxes, the same predicates), so it
// reports nothing the whole-mesh run would not. Hence: some tile self-intersects ⇔ the mesh does.
// The answer does not depend on k (CheckOptions::faces_per_tile) or on the thread count.
//
// Why it is faster: CGAL's box intersection and its pair tests then work on ~10⁴ faces that fit
// in the cache (its own parallel mode shuffles the whole mesh's boxes at random first, which costs
// more CPU on two cores than it saves). It relies on no face having a box much larger than a
// tile — true for build_grid_solid's solids, whose bottom is a graded grid, not one big fan.
bool tiled_self_intersection(const Mesh& m, const Solid& solid, const CheckOptions& o) {
  const std::size_t nf = solid.faces.size();
  if (nf == 0) return false;
  double x0 = solid.vertices.front()[0], x1 = x0, y0 = solid.vertices.front()[1], y1 = y0;
  for (const auto& v : solid.vertices) {
    x0 = std::min(x0, v[0]), x1 = std::max(x1, v[0]);
    y0 = std::min(y0, v[1]), y1 = std::max(y1, v[1]);
  }
  const int k =
      std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(nf) / o.faces_per_tile))), 1, 4096);
  const double wx = x1 > x0 ? (x1 - x0) / k : 1.0, wy = y1 > y0 ? (y1 - y0) / k : 1.0;
  auto col = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - x0) / wx)), 0, k - 1); };
  auto row = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - y0) / wy)), 0, k - 1); };
  // Tile ranges per face, then the faces of each tile in increasing index order (counting sort).
  std::vector<std::array<int, 4>> range(nf);
  std::vector<std::size_t> start(static_cast<std::size_t>(k) * k + 1, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& a = solid.vertices[solid.faces[f][0]];
    const auto& b = solid.vertices[solid.faces[f][1]];
    const auto& c = solid.vertices[solid.faces[f][2]];
    const int a0 = col(std::min({a[0], b[0], c[0]})), a1 = col(std::max({a[0], b[0], c[0]}));
    const int b0 = row(std::min({a[1], b[1], c[1]})), b1 = row(std::max({a[1], b[1], c[1]}));
    range[f] = {a0, a1, b0, b1};
    for (int tb = b0; tb <= b1; ++tb)
      for (int ta = a0; ta <= a1; ++ta) ++start[static_cast<std::size_t>(tb) * k + ta + 1];
  }
  for (std::size_t t = 1; t < start.size(); ++t) start[t] += start[t - 1];
  std::vector<Mesh::Face_index> members(start.back());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int tb = range[f][2]; tb <= range[f][3]; ++tb)
      for (int ta = range[f][0]; ta <= range[f][1]; ++ta)
        members[fill[static_cast<std::size_t>(tb) * k + ta]++] =
            Mesh::Face_index(static_cast<Mesh::size_type>(f));
  range.clear();
  range.shrink_to_fit();
  // Tiles pulled from a shared counter by the threads; the first hit stops the others (the answer
  // is an OR, the same for any order).
  std::atomic<std::size_t> next{0};
  std::atomic<bool> hit{false};
  const std::size_t tiles = static_cast<std::size_t>(k) * k;
  auto worker = [&] {
    for (std::size_t t; !hit.load(std::memory_order_relaxed) && (t = next++) < tiles;) {
      if (start[t] == start[t + 1]) continue;
      const CGAL::Iterator_range<const Mesh::Face_index*> faces(members.data() + start[t],
                                                                members.data() + start[t + 1]);
      if (PMP::does_self_intersect<CGAL::Sequential_tag>(faces, m)) hit = true;
    }
  };
  run_on_threads(o.threads, worker);
  return hit;
}

}  // namespace

SolidCheck check_solid(const Solid& solid, const CheckOptions& options) {
  options.validate();
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const auto t_build = Clock::now();
  Mesh m;
  m.reserve(static_cast<Mesh::size_type>(solid.vertices.size()),
            static_cast<Mesh::size_type>(3 * solid.faces.size() / 2),
            static_cast<Mesh::size_type>(solid.faces.size()));
  std::vector<Mesh::Vertex_index> vi;
  vi.reserve(solid.vertices.size());
  for (const auto& v : solid.vertices) vi.push_back(m.add_vertex(K::Point_3(v[0], v[1], v[2])));
  SolidCheck c;
  for (const auto& v : solid.vertices)
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return c;  // not valid
  for (const auto& f : solid.faces) {
    if (f[0] >= vi.size() || f[1] >= vi.size() || f[2] >= vi.size())
      throw Error(ErrorCode::kInvalidArgument, "solid: a face refers to a missing vertex");
    if (m.add_face(vi[f[0]], vi[f[1]], vi[f[2]]) == Mesh::null_face()) return c;  // non-manifold: not valid
  }
  c.vertices = m.number_of_vertices();
  c.faces = m.number_of_faces();
  c.seconds_build = since(t_build);
  const auto t_valid = Clock::now();
  c.valid = CGAL::is_valid_polygon_mesh(m) && CGAL::is_triangle_mesh(m);
  c.closed = CGAL::is_closed(m);
  c.seconds_validity = since(t_valid);
  if (!c.valid || !c.closed) return c;
  // The self-intersection test (the costly one: box intersection + exact predicates over all face
  // pairs whose boxes overlap, split into tiles: tiled_self_intersection) reads the mesh on the
  // worker threads while a second thread checks the orientation and the volume; nothing writes to
  // `m` until both are done.
  auto self_intersects = std::async(std::launch::async, [&m, &solid, &options, since] {
    const auto t = Clock::now();
    const bool hit = tiled_self_intersection(m, solid, options);
    return std::make_pair(hit, since(t));
  });
  const auto t_orient = Clock::now();
  c.outward = PMP::is_outward_oriented(m);
  c.volume_mm3 = CGAL::to_double(PMP::volume(m));
  c.seconds_orientation_volume = since(t_orient);
  const auto [hit, seconds] = self_intersects.get();
  c.self_intersecting = hit;
  c.seconds_self_intersection = seconds;
  return c;
}

}  // namespace appfab::mesh
