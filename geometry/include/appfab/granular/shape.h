// The boundary of a homogeneous medium that stands in for a granular aggregate (spec §5.1, §5.3): a slab,
// a sphere, or a closed triangle mesh; the queries volumetric path tracing and the diffusion switch need.
//
// Contract (lengths in mm, directions unit vectors)
//   SlabShape: the medium 0 <= z <= thickness_mm (> 0, +infinity: a half-space below z = 0).
//   SphereShape: centre (0, 0, radius_mm), radius_mm > 0 (its top point is the origin).
//   MeshShape::from_solid(solid, what): a closed, outward-oriented, self-intersection-free triangle mesh
//     (checked with CGAL by mesh::check_solid; Error(kInvalidArgument) naming `what` and the failed
//     check: "not closed", "not outward", "self-intersecting", "not a valid polygon mesh"), queried with
//     a CGAL AABB tree over its faces (Simple_cartesian<double>). Copies share the tree.
//   Queries of all three (a Hit holds the distance t_mm, the point, the outward unit normal there and
//   the face index, -1 for the analytic shapes):
//     exit(p, d, skip_face, hit): from a point inside (or on the boundary, on face skip_face), the
//       first boundary point along d; false when there is none (a half-space, going down).
//     enter(p, d, skip_face, hit): from a point outside, the first boundary point along d (the ray
//       enters there); false when it misses.
//     nearest(p, hit): the nearest boundary point to p (t_mm = its distance); for a mesh the normal is
//       the direction from p to that point (the outward normal seen from inside, also at edges).
//     inside(p): p inside the medium (analytic; for a mesh by the parity of a ray's crossings).
//   Errors: Error(kInvalidArgument) naming the field for a size out of range.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <variant>

#include "appfab/mesh/solid.h"

namespace appfab::granular {

using Vec3 = std::array<double, 3>;

struct Hit {
  double t_mm = 0;
  Vec3 point{}, normal{};
  int face = -1;
};

struct SlabShape {
  double thickness_mm = std::numeric_limits<double>::infinity();
  void validate() const;
};

struct SphereShape {
  double radius_mm = 1;
  void validate() const;
};

class MeshShape {
 public:
  static MeshShape from_solid(const mesh::Solid& solid, const std::string& what);
  bool exit(const Vec3& p, const Vec3& d, int skip_face, Hit& hit) const;
  bool enter(const Vec3& p, const Vec3& d, int skip_face, Hit& hit) const;
  void nearest(const Vec3& p, Hit& hit) const;
  bool inside(const Vec3& p) const;
  const Vec3& face_normal(int face) const;  // outward unit normal of a face
  std::size_t faces() const;
  double volume_mm3() const;
  // The ray offset of the queries: 1e-7 of the bounding box's diagonal (a hit closer than ten
  // times it is the point's own surface, not a gap: vpt.h's re-entry ignores it).
  double tolerance_mm() const;

  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
};

using Shape = std::variant<SlabShape, SphereShape, MeshShape>;

// A closed mesh of a sphere (an icosahedron subdivided `subdivisions` times, vertices on the sphere):
// the test shape that has an analytic twin. subdivisions in [0, 7].
mesh::Solid icosphere(double radius_mm, const Vec3& centre_mm, int subdivisions);

}  // namespace appfab::granular
