// Small vector helpers of the granular tracers (internal header).
#pragma once

#include <algorithm>
#include <cmath>

#include "appfab/granular/shape.h"
#include "appfab/optics/rng.h"

namespace appfab::granular::detail {

inline Vec3 add(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// An orthonormal basis around a unit n (Duff et al. 2017, "Building an orthonormal basis, revisited").
inline void basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1 / (sign + n[2]), b = n[0] * n[1] * a;
  t1 = {1 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
  t2 = {b, sign + n[1] * n[1] * a, -n[1]};
}

// Direction at angle acos(ct) from n, uniform azimuth.
inline Vec3 around(const Vec3& n, double ct, optics::Rng& rng) {
  const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
  double cp, sp;
  optics::unit_azimuth(rng, cp, sp);
  Vec3 t1, t2;
  basis(n, t1, t2);
  return {st * (cp * t1[0] + sp * t2[0]) + ct * n[0], st * (cp * t1[1] + sp * t2[1]) + ct * n[1],
          st * (cp * t1[2] + sp * t2[2]) + ct * n[2]};
}

}  // namespace appfab::granular::detail
