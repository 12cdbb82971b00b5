// Boundaries of the homogeneous medium (shape.h). The mesh queries are CGAL's AABB tree (the one CGAL
// translation unit of the module).
#include "appfab/granular/shape.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "appfab/core/error.h"

namespace appfab::granular {

void SlabShape::validate() const {
  require(thickness_mm > 0 && !std::isnan(thickness_mm), "slab.thickness_mm", thickness_mm,
          "must be > 0 (+inf: half-space)");
}

void SphereShape::validate() const {
  require(std::isfinite(radius_mm) && radius_mm > 0, "sphere.radius_mm", radius_mm, "must be finite and > 0");
}

namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;
}  // namespace

struct MeshShape::Impl {
  std::vector<Triangle> triangles;
  std::vector<Vec3> normals;
  Tree tree;
  double volume_mm3 = 0;
  double epsilon_mm = 0;  // 1e-7 of the bounding box's diagonal
};

namespace {
Vec3 to_vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

// The first crossing of the ray (p, d) with a face other than skip; false if none.
// The ray starts m.epsilon_mm along d (so that a point on an edge or vertex does not meet the faces
// around it again at t = 0, which would make a path bounce in place).
bool first_crossing(const MeshShape::Impl& m, const Vec3& p, const Vec3& d, int skip, Hit& hit) {
  const double e = m.epsilon_mm;
  const K::Ray_3 ray(K::Point_3(p[0] + e * d[0], p[1] + e * d[1], p[2] + e * d[2]),
                     K::Vector_3(d[0], d[1], d[2]));
  const Iterator begin = m.triangles.begin();
  // Skip the face the point lies on, and faces parallel to the ray (a ray in a face's plane grazes it,
  // it does not cross it: at a vertex or edge of a box the side faces would otherwise stop it at t = 0).
  const auto skip_fn = [&](const Iterator& it) {
    const int f = int(it - begin);
    const Vec3& n = m.normals[std::size_t(f)];
    return f == skip || std::fabs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) < 1e-12;
  };
  const auto result = m.tree.first_intersection(ray, skip_fn);
  if (!result) return false;
  const K::Point_3* q = boost::get<K::Point_3>(&result->first);
  if (q == nullptr) {  // a segment (the ray runs in the face's plane): take its nearer end
    const K::Segment_3* s = boost::get<K::Segment_3>(&result->first);
    if (s == nullptr) return false;
    const double d0 = CGAL::squared_distance(ray.source(), s->source());
    const double d1 = CGAL::squared_distance(ray.source(), s->target());
    q = d0 <= d1 ? &s->source() : &s->target();
  }
  hit.point = to_vec(*q);
  hit.t_mm = e + std::sqrt(CGAL::squared_distance(ray.source(), *q));
  hit.face = int(result->second - begin);
  hit.normal = m.normals[std::size_t(hit.face)];
  return true;
}
}  // namespace

MeshShape MeshShape::from_solid(const mesh::Solid& solid, const std::string& what) {
  require(!solid.faces.empty(), what + ": the mesh has no faces");
  const mesh::SolidCheck c = mesh::check_solid(solid);
  require(c.valid, what + ": not a valid polygon mesh (non-manifold or non-finite)");
  require(c.closed, what + ": the mesh is not closed (a medium needs a closed boundary)");
  require(!c.self_intersecting, what + ": the mesh is self-intersecting");
  require(c.outward, what + ": the mesh is not oriented outward");
  require(c.volume_mm3 > 0, what + ": the mesh has no volume");
  auto impl = std::make_shared<Impl>();
  impl->volume_mm3 = c.volume_mm3;
  for (const auto& f : solid.faces) {
    const auto& a = solid.vertices[f[0]];
    const auto& b = solid.vertices[f[1]];
    const auto& e = solid.vertices[f[2]];
    impl->triangles.emplace_back(K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]),
                                 K::Point_3(e[0], e[1], e[2]));
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{e[0] - a[0], e[1] - a[1], e[2] - a[2]};
    Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x /= len;
    impl->normals.push_back(n);
  }
  impl->tree.insert(impl->triangles.begin(), impl->triangles.end());
  impl->tree.build();
  const auto box = impl->tree.bbox();
  impl->epsilon_mm =
      1e-9 * std::sqrt(std::pow(box.xmax() - box.xmin(), 2) + std::pow(box.ymax() - box.ymin(), 2) +
                       std::pow(box.zmax() - box.zmin(), 2));
  impl->tree.accelerate_distance_queries();
  MeshShape s;
  s.impl_ = std::move(impl);
  return s;
}

bool MeshShape::exit(const Vec3& p, const Vec3& d, int skip_face, Hit& hit) const {
  return first_crossing(*impl_, p, d, skip_face, hit);
}
bool MeshShape::enter(const Vec3& p, const Vec3& d, int skip_face, Hit& hit) const {
  return first_crossing(*impl_, p, d, skip_face, hit);
}

void MeshShape::nearest(const Vec3& p, Hit& hit) const {
  const K::Point_3 q(p[0], p[1], p[2]);
  const auto [point, it] = impl_->tree.closest_point_and_primitive(q);
  hit.point = to_vec(point);
  hit.face = int(it - impl_->triangles.begin());
  Vec3 n{hit.point[0] - p[0], hit.point[1] - p[1], hit.point[2] - p[2]};
  hit.t_mm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (hit.t_mm > 0) {
    for (double& x : n) x /= hit.t_mm;
    hit.normal = n;
  } else {
    hit.normal = impl_->normals[std::size_t(hit.face)];
  }
}

bool MeshShape::inside(const Vec3& p) const {
  // Parity of the crossings of a ray in a fixed, generic direction (not along any axis).
  const K::Ray_3 ray(K::Point_3(p[0], p[1], p[2]), K::Vector_3(0.5773, 0.5774, 0.5776));
  return impl_->tree.number_of_intersected_primitives(ray) % 2 == 1;
}

const Vec3& MeshShape::face_normal(int face) const { return impl_->normals.at(std::size_t(face)); }
double MeshShape::tolerance_mm() const { return impl_->epsilon_mm; }
std::size_t MeshShape::faces() const { return impl_->triangles.size(); }
double MeshShape::volume_mm3() const { return impl_->volume_mm3; }

mesh::Solid icosphere(double radius_mm, const Vec3& centre, int subdivisions) {
  require(std::isfinite(radius_mm) && radius_mm > 0, "icosphere.radius_mm", radius_mm, "must be > 0");
  require(subdivisions >= 0 && subdivisions <= 7, "icosphere.subdivisions", subdivisions,
          "must be in [0, 7]");
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto unit = [](Vec3 a) {
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    return Vec3{a[0] / l, a[1] / l, a[2] / l};
  };
  for (auto& x : v) x = unit(x);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(unit({v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2]}));
      const auto id = std::uint32_t(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& tri : f) {
      const std::uint32_t a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                          c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  mesh::Solid solid;
  for (const auto& x : v)
    solid.vertices.push_back(
        {centre[0] + radius_mm * x[0], centre[1] + radius_mm * x[1], centre[2] + radius_mm * x[2]});
  solid.faces = f;
  return solid;
}

}  // namespace appfab::granular
