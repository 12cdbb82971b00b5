// Height-field solids and their writers (no CGAL here: see check.cpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/mesh/solid.h"

namespace appfab::mesh {

namespace {

// The bottom (z = 0) under an nx × ny grid whose rim bottom vertices are `bottom` (in the rim order
// of build_grid_solid), faces counter-clockwise seen from below.
//
// A coarse grid at z = 0 with lines every kBottomStep samples (and on the last sample); its nodes on
// the rim are the rim's bottom vertices, its interior nodes are new vertices. Each coarse cell is
// fanned from one corner: a cell on the rim also holds the rim vertices of its rim edge(s), and
// its fan starts at the corner that lies on no rim edge of the cell (there is one: with at least 2
// coarse cells a direction no cell touches both opposite rims), so no triangle is degenerate.
// Every bottom triangle therefore spans at most kBottomStep samples a direction: its bounding box
// overlaps only those of nearby faces, which keeps the self-intersection check (check.cpp) local;
// a single fan from the centre would make every pair of its ~4·n triangles a candidate pair.
// Grids with fewer than 3 samples a direction use that centre fan (they are tiny).
constexpr int kBottomStep = 32;

void add_bottom(Solid& s, const std::vector<double>& xs, const std::vector<double>& ys,
                const std::vector<std::uint32_t>& bottom) {
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  if (nx < 3 || ny < 3) {
    const auto centre = static_cast<std::uint32_t>(s.vertices.size());
    s.vertices.push_back({0.5 * (xs.front() + xs.back()), 0.5 * (ys.front() + ys.back()), 0.0});
    for (std::size_t k = 0; k < bottom.size(); ++k)
      s.faces.push_back({centre, bottom[(k + 1) % bottom.size()], bottom[k]});
    return;
  }
  // Bottom vertex of rim sample (i, j), from its position in the rim order.
  auto rim_bottom = [&](int i, int j) -> std::uint32_t {
    std::size_t k;
    if (j == 0 && i < nx - 1)
      k = static_cast<std::size_t>(i);
    else if (i == nx - 1 && j < ny - 1)
      k = static_cast<std::size_t>(nx - 1 + j);
    else if (j == ny - 1 && i > 0)
      k = static_cast<std::size_t>(nx - 1 + ny - 1 + (nx - 1 - i));
    else
      k = static_cast<std::size_t>(2 * (nx - 1) + ny - 1 + (ny - 1 - j));  // i == 0, j > 0
    return bottom[k];
  };
  auto lines = [](int n) {
    const int step = std::min(kBottomStep, (n - 1) / 2);  // >= 2 coarse cells
    std::vector<int> at;
    for (int k = 0; k < n - 1; k += step) at.push_back(k);
    at.push_back(n - 1);
    return at;
  };
  const std::vector<int> cx = lines(nx), cy = lines(ny);
  const int mx = static_cast<int>(cx.size()), my = static_cast<int>(cy.size());
  std::vector<std::uint32_t> node(static_cast<std::size_t>(mx) * my);
  for (int b = 0; b < my; ++b)
    for (int a = 0; a < mx; ++a) {
      const int i = cx[a], j = cy[b];
      auto& id = node[static_cast<std::size_t>(b) * mx + a];
      if (a == 0 || a == mx - 1 || b == 0 || b == my - 1) {
        id = rim_bottom(i, j);
      } else {
        id = static_cast<std::uint32_t>(s.vertices.size());
        s.vertices.push_back({xs[i], ys[j], 0.0});
      }
    }
  std::vector<std::uint32_t> poly;
  for (int b = 0; b + 1 < my; ++b)
    for (int a = 0; a + 1 < mx; ++a) {
      const bool low = b == 0, high = b + 2 == my, left = a == 0, right = a + 2 == mx;
      const int i0 = cx[a], i1 = cx[a + 1], j0 = cy[b], j1 = cy[b + 1];
      // The cell's boundary counter-clockwise seen from above, starting at its corner (i0, j0);
      // rim edges carry every rim vertex, inner edges only their ends. corner[c]: index in poly.
      poly.clear();
      int corner[4];
      corner[0] = 0;
      for (int i = i0; i < i1; ++i)
        if (low || i == i0)
          poly.push_back(low ? rim_bottom(i, j0) : node[static_cast<std::size_t>(b) * mx + a]);
      corner[1] = static_cast<int>(poly.size());
      for (int j = j0; j < j1; ++j)
        if (right || j == j0)
          poly.push_back(right ? rim_bottom(i1, j) : node[static_cast<std::size_t>(b) * mx + a + 1]);
      corner[2] = static_cast<int>(poly.size());
      for (int i = i1; i > i0; --i)
        if (high || i == i1)
          poly.push_back(high ? rim_bottom(i, j1) : node[static_cast<std::size_t>(b + 1) * mx + a + 1]);
      corner[3] = static_cast<int>(poly.size());
      for (int j = j1; j > j0; --j)
        if (left || j == j1)
          poly.push_back(left ? rim_bottom(i0, j) : node[static_cast<std::size_t>(b + 1) * mx + a]);
      // Fan corner: on no rim edge of this cell (x side away from a left rim, y side away from a
      // low rim). Corners 0..3: (i0, j0), (i1, j0), (i1, j1), (i0, j1).
      const int apex = left ? (low ? 2 : 1) : (low ? 3 : 0);
      const int p = static_cast<int>(poly.size()), at = corner[apex];
      for (int t = 1; t + 1 < p; ++t)  // clockwise from above = counter-clockwise from below
        s.faces.push_back({poly[at], poly[(at + t + 1) % p], poly[(at + t) % p]});
    }
}

}  // namespace

Solid build_heightfield_solid(const HeightMap& top) {
  top.validate();
  std::vector<double> xs(static_cast<std::size_t>(top.nx)), ys(static_cast<std::size_t>(top.ny));
  for (int i = 0; i < top.nx; ++i) xs[i] = top.x_mm(i);
  for (int j = 0; j < top.ny; ++j) ys[j] = top.y_mm(j);
  return build_grid_solid(xs, ys, top.z_mm);
}

Solid build_grid_solid(const std::vector<double>& xs, const std::vector<double>& ys,
                       const std::vector<float>& z) {
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  require(nx >= 2 && ny >= 2, "solid grid nx", nx, "a solid needs at least 2 x 2 samples");
  require(z.size() == xs.size() * ys.size(), "solid grid: z must hold nx * ny heights");
  for (int i = 0; i + 1 < nx; ++i) require(xs[i + 1] > xs[i], "solid grid x", xs[i + 1], "must increase");
  for (int j = 0; j + 1 < ny; ++j) require(ys[j + 1] > ys[j], "solid grid y", ys[j + 1], "must increase");
  auto at = [&](int i, int j) { return z[static_cast<std::size_t>(j) * nx + i]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (!(at(i, j) > 0))
        throw Error(ErrorCode::kInvalidArgument, "height map sample (" + std::to_string(i) + ", " +
                                                     std::to_string(j) + ") z = " + std::to_string(at(i, j)) +
                                                     " mm: a solid needs z > 0 everywhere");
  Solid s;
  s.vertices.reserve(static_cast<std::size_t>(nx) * ny + 2 * (nx + ny) + 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) s.vertices.push_back({xs[i], ys[j], static_cast<double>(at(i, j))});
  auto tv = [nx](int i, int j) { return static_cast<std::uint32_t>(j * nx + i); };
  // Top: cell (i, j)–(i+1, j+1), diagonal (i, j+1)–(i+1, j); CCW seen from above (+z).
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      s.faces.push_back({tv(i, j), tv(i + 1, j), tv(i, j + 1)});
      s.faces.push_back({tv(i + 1, j), tv(i + 1, j + 1), tv(i, j + 1)});
    }
  // The rim, counter-clockwise seen from above: bottom edge (j = 0) left→right, right edge up,
  // top edge right→left, left edge down.
  std::vector<std::uint32_t> rim;
  for (int i = 0; i < nx - 1; ++i) rim.push_back(tv(i, 0));
  for (int j = 0; j < ny - 1; ++j) rim.push_back(tv(nx - 1, j));
  for (int i = nx - 1; i > 0; --i) rim.push_back(tv(i, ny - 1));
  for (int j = ny - 1; j > 0; --j) rim.push_back(tv(0, j));
  std::vector<std::uint32_t> bottom(rim.size());
  for (std::size_t k = 0; k < rim.size(); ++k) {
    const auto& v = s.vertices[rim[k]];
    bottom[k] = static_cast<std::uint32_t>(s.vertices.size());
    s.vertices.push_back({v[0], v[1], 0.0});
  }
  const std::size_t r = rim.size();
  for (std::size_t k = 0; k < r; ++k) {
    const std::size_t k1 = (k + 1) % r;
    // Side wall quad (rim k, rim k1, bottom k1, bottom k), outward normal: rim runs CCW from above.
    s.faces.push_back({rim[k], bottom[k], bottom[k1]});
    s.faces.push_back({rim[k], bottom[k1], rim[k1]});
  }
  add_bottom(s, xs, ys, bottom);
  return s;
}

double signed_volume_mm3(const Solid& solid) {
  double v = 0;
  for (const auto& f : solid.faces) {
    const auto& a = solid.vertices[f[0]];
    const auto& b = solid.vertices[f[1]];
    const auto& c = solid.vertices[f[2]];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6.0;
}

void require_valid_solid(const SolidCheck& c, const std::string& what) {
  auto fail = [&](const std::string& why) {
    throw Error(ErrorCode::kInternal, what + ": mesh check failed: " + why);
  };
  if (!c.valid) fail("not a valid polygon mesh");
  if (!c.closed) fail("not closed");
  if (c.self_intersecting) fail("self-intersecting");
  if (!c.outward) fail("not outward oriented");
  if (!(c.volume_mm3 > 0)) fail("volume " + std::to_string(c.volume_mm3) + " mm^3 is not positive");
}

void write_stl_binary(const std::string& path, const Solid& solid, const std::array<double, 3>& offset_mm) {
  write_file_atomic(path, stl_binary_bytes(solid, offset_mm));
}

std::string stl_binary_bytes(const Solid& solid, const std::array<double, 3>& offset_mm) {
  // Binary STL: 80-byte header, uint32 count, per facet 12 float32 (normal, 3 vertices) + uint16.
  std::string out(84 + 50 * solid.faces.size(), '\0');
  const char header[] = "appfab lens solid, binary STL, millimetres";
  std::memcpy(out.data(), header, sizeof(header) - 1);
  const auto n = static_cast<std::uint32_t>(solid.faces.size());
  std::memcpy(out.data() + 80, &n, 4);  // little-endian hosts (x86-64, aarch64)
  char* p = out.data() + 84;
  for (const auto& f : solid.faces) {
    const auto& a = solid.vertices[f[0]];
    const auto& b = solid.vertices[f[1]];
    const auto& c = solid.vertices[f[2]];
    const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len > 0) nx /= len, ny /= len, nz /= len;
    float rec[12] = {static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz)};
    for (int k = 0; k < 3; ++k) {
      const auto& v = solid.vertices[f[k]];
      for (int d = 0; d < 3; ++d) rec[3 + 3 * k + d] = static_cast<float>(v[d] + offset_mm[d]);
    }
    std::memcpy(p, rec, 48);
    p += 50;
  }
  return out;
}

void write_obj(const std::string& path, const Solid& solid) { write_file_atomic(path, obj_text(solid)); }

std::string obj_text(const Solid& solid) {
  // std::to_chars into one preallocated buffer (no stream formatting, no reallocation).
  // Bounds: a 9-significant-digit double is at most 16 characters ("-1.23456789e-100"), an index
  // at most 10 digits.
  constexpr std::size_t kVertexLine = 2 + 3 * 17 + 1, kFaceLine = 2 + 3 * 11 + 1;
  const char header[] = "# appfab lens solid, millimetres\n";
  std::string out(sizeof(header) - 1 + kVertexLine * solid.vertices.size() + kFaceLine * solid.faces.size(),
                  '\0');
  char* p = out.data();
  char* const end = out.data() + out.size();
  std::memcpy(p, header, sizeof(header) - 1);
  p += sizeof(header) - 1;
  for (const auto& v : solid.vertices) {
    *p++ = 'v';
    for (int d = 0; d < 3; ++d) {
      *p++ = ' ';
      p = std::to_chars(p, end, v[d], std::chars_format::general, 9).ptr;
    }
    *p++ = '\n';
  }
  for (const auto& f : solid.faces) {
    *p++ = 'f';
    for (int k = 0; k < 3; ++k) {
      *p++ = ' ';
      p = std::to_chars(p, end, f[k] + 1).ptr;
    }
    *p++ = '\n';
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
  return out;
}

}  // namespace appfab::mesh
