#include "appfab/cam/surface.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::cam {
namespace {

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

std::vector<Triangle> parse_ascii_stl(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  std::string tok;
  std::vector<Triangle> tris;
  Triangle t{};
  int nv = 0;
  while (in >> tok) {
    if (tok == "vertex") {
      if (nv >= 3) throw Error(ErrorCode::kFormat, "'" + path + "': a facet with more than 3 vertices");
      for (int c = 0; c < 3; ++c)
        if (!(in >> t.v[nv][c]) || !std::isfinite(t.v[nv][c]))
          throw Error(ErrorCode::kFormat,
                      "'" + path + "': bad vertex coordinate in facet " + std::to_string(tris.size() + 1));
      ++nv;
    } else if (tok == "endfacet") {
      if (nv != 3)
        throw Error(ErrorCode::kFormat, "'" + path + "': facet " + std::to_string(tris.size() + 1) + " has " +
                                            std::to_string(nv) + " vertices");
      tris.push_back(t);
      nv = 0;
    }
  }
  return tris;
}

}  // namespace

std::vector<Triangle> read_stl(const std::string& path) {
  const std::string data = read_file(path);
  if (data.empty()) throw Error(ErrorCode::kFormat, "'" + path + "': empty STL file");
  std::vector<Triangle> tris;
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    binary = data.size() == 84 + static_cast<std::size_t>(n) * 50;
  }
  if (binary) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    tris.resize(n);
    for (std::uint32_t k = 0; k < n; ++k) {
      const char* rec = data.data() + 84 + static_cast<std::size_t>(k) * 50 + 12;
      for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c) {
          float f;
          std::memcpy(&f, rec + (v * 3 + c) * 4, 4);
          if (!std::isfinite(f))
            throw Error(ErrorCode::kFormat,
                        "'" + path + "': non-finite vertex in triangle " + std::to_string(k + 1));
          tris[k].v[v][c] = f;
        }
    }
  } else if (data.compare(0, 5, "solid") == 0) {
    tris = parse_ascii_stl(data, path);
  } else {
    throw Error(
        ErrorCode::kFormat,
        "'" + path + "': not an STL file (binary size does not match its triangle count, no 'solid' header)");
  }
  if (tris.empty()) throw Error(ErrorCode::kFormat, "'" + path + "': the STL has no triangles");
  return tris;
}

void check_manifold(const std::vector<Triangle>& tris, const std::string& what) {
  // Weld vertices exactly (STL writers repeat coordinates bit for bit), then count directed edges.
  std::map<std::array<double, 3>, int> ids;
  auto id = [&](const std::array<double, 3>& p) {
    auto [it, inserted] = ids.emplace(p, static_cast<int>(ids.size()));
    return it->second;
  };
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : tris) {
    const int a = id(t.v[0]), b = id(t.v[1]), c = id(t.v[2]);
    if (a == b || b == c || a == c) continue;  // degenerate sliver: no area, no edges
    for (auto e : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) ++directed[e];
  }
  std::vector<std::array<double, 3>> pos(ids.size());
  for (const auto& [p, k] : ids) pos[static_cast<std::size_t>(k)] = p;
  for (const auto& [e, n] : directed) {
    const auto rev = directed.find({e.second, e.first});
    const int m = rev == directed.end() ? 0 : rev->second;
    if (n != 1 || m != 1) {
      const auto& p = pos[static_cast<std::size_t>(e.first)];
      const auto& q = pos[static_cast<std::size_t>(e.second)];
      std::ostringstream o;
      o << what << ": the mesh is " << (m == 0 ? "open" : "non-manifold") << ": the edge (" << p[0] << ", "
        << p[1] << ", " << p[2] << ") - (" << q[0] << ", " << q[1] << ", " << q[2] << ") is used by " << n + m
        << " triangle(s)" << (n > 1 ? " with the same orientation" : "")
        << " (a closed solid needs exactly 2)";
      throw Error(ErrorCode::kFormat, o.str());
    }
  }
}

HeightMap rasterise_stl(const std::vector<Triangle>& tris, double pixel_mm) {
  require(pixel_mm > 0 && std::isfinite(pixel_mm), "stl pixel_mm", pixel_mm, "must be > 0");
  require(!tris.empty(), "STL: no triangles");
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, z0 = 1e300;
  for (const auto& t : tris)
    for (const auto& v : t.v) {
      x0 = std::min(x0, v[0]), x1 = std::max(x1, v[0]);
      y0 = std::min(y0, v[1]), y1 = std::max(y1, v[1]);
      z0 = std::min(z0, v[2]);
    }
  // The grid covers the mesh's footprint and is centred on it: every sample centre lies inside the
  // footprint (the outer ones at most half a pixel in from its edges, on both sides), so on a
  // rectangular footprint every sample is the top surface. A grid starting at the footprint's corner
  // instead puts its last column and row beyond the far edges when the extent is not a whole number
  // of pixels (a lens's STL: 99.9375 mm at 0.05 mm, or 9.95 mm with float rounding), where no top
  // triangle lies: those samples took the base, a wall of the mesh's bottom inside the design. The
  // tolerance (a thousandth of a pixel) absorbs the STL's float32 coordinates (9.95 mm from 1.025 to
  // 10.975 reads as 199.000008 pixels of 0.05 mm: 199).
  const double wx = x1 - x0, wy = y1 - y0;
  const int nx = std::max(1, static_cast<int>(std::ceil(wx / pixel_mm - 1e-3)));
  const int ny = std::max(1, static_cast<int>(std::ceil(wy / pixel_mm - 1e-3)));
  require(static_cast<double>(nx) * ny <= 4e8, "STL raster samples", static_cast<double>(nx) * ny,
          "too many (use a coarser pixel)");
  HeightMap m(nx, ny, pixel_mm, x0 + 0.5 * (wx - nx * pixel_mm), y0 + 0.5 * (wy - ny * pixel_mm),
              -std::numeric_limits<float>::infinity());
  for (const auto& t : tris) {
    const auto &a = t.v[0], &b = t.v[1], &c = t.v[2];
    const double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if (std::abs(det) < 1e-15) continue;  // vertical or degenerate: the neighbours carry the surface
    const double tx0 = std::min({a[0], b[0], c[0]}), tx1 = std::max({a[0], b[0], c[0]});
    const double ty0 = std::min({a[1], b[1], c[1]}), ty1 = std::max({a[1], b[1], c[1]});
    const int i0 = std::max(0, static_cast<int>(std::floor((tx0 - x0) / pixel_mm - 0.5)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::ceil((tx1 - x0) / pixel_mm - 0.5)));
    const int j0 = std::max(0, static_cast<int>(std::floor((ty0 - y0) / pixel_mm - 0.5)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::ceil((ty1 - y0) / pixel_mm - 0.5)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double px = m.x_mm(i), py = m.y_mm(j);
        const double l1 = ((px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1])) / det;
        const double l2 = ((b[0] - a[0]) * (py - a[1]) - (px - a[0]) * (b[1] - a[1])) / det;
        const double l0 = 1 - l1 - l2;
        const double eps = -1e-9;
        if (l0 < eps || l1 < eps || l2 < eps) continue;
        const float z = static_cast<float>(l0 * a[2] + l1 * b[2] + l2 * c[2]);
        m.at(i, j) = std::max(m.at(i, j), z);
      }
  }
  for (float& z : m.z_mm)
    if (!std::isfinite(z)) z = static_cast<float>(z0);
  return m;
}

HeightMap test_surface(const std::string& kind, double size_mm, double pixel_mm) {
  require(size_mm > 0 && pixel_mm > 0 && size_mm / pixel_mm <= 20000, "test surface size_mm / pixel_mm",
          size_mm / pixel_mm, "need size_mm > 0, pixel_mm > 0 and at most 20000 samples a side");
  const int n = std::max(1, static_cast<int>(std::lround(size_mm / pixel_mm)));
  HeightMap m(n, n, pixel_mm, 0, 0);
  const double c = 0.5 * n * pixel_mm;
  const double slope = std::tan(70.0 * 3.14159265358979323846 / 180.0), Rs = 2 * size_mm;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double dx = m.x_mm(i) - c, dy = m.y_mm(j) - c;
      double z = 0;
      if (kind == "flat") {
        z = 2;
      } else if (kind == "mesa") {
        const double d = std::max(std::abs(dx), std::abs(dy)) - 0.15 * size_mm;
        z = 1 + std::clamp(2 - d * slope, 0.0, 2.0);
      } else if (kind == "dome") {
        z = 3 - Rs + std::sqrt(std::max(0.0, Rs * Rs - dx * dx - dy * dy));
      } else {
        throw Error(ErrorCode::kInvalidArgument,
                    "test surface kind '" + kind + "': expected flat, mesa or dome");
      }
      m.at(i, j) = static_cast<float>(z);
    }
  return m;
}

HeightMap refine_triangulated(const HeightMap& m, int n) {
  m.validate();
  require(n >= 1, "refine factor", n, "must be >= 1");
  require(m.nx >= 2 && m.ny >= 2, "refine: the map needs at least 2 x 2 samples");
  const int fx = (m.nx - 1) * n + 1, fy = (m.ny - 1) * n + 1;
  require(static_cast<double>(fx) * fy <= 4e8, "refined samples", static_cast<double>(fx) * fy, "too many");
  const double p = m.pixel_mm / n;
  HeightMap f(fx, fy, p, m.origin_x_mm + 0.5 * m.pixel_mm - 0.5 * p,
              m.origin_y_mm + 0.5 * m.pixel_mm - 0.5 * p);
  for (int k = 0; k < fy; ++k)
    for (int l = 0; l < fx; ++l) {
      const int i = std::min(l / n, m.nx - 2), j = std::min(k / n, m.ny - 2);
      const double u = static_cast<double>(l - i * n) / n, v = static_cast<double>(k - j * n) / n;
      const double z00 = m.at(i, j), z10 = m.at(i + 1, j), z01 = m.at(i, j + 1), z11 = m.at(i + 1, j + 1);
      // Triangles (00, 10, 01) below the diagonal u + v = 1 and (10, 11, 01) above it.
      const double z = u + v <= 1 ? z00 + u * (z10 - z00) + v * (z01 - z00)
                                  : z11 + (1 - u) * (z01 - z11) + (1 - v) * (z10 - z11);
      f.at(l, k) = static_cast<float>(z);
    }
  return f;
}

HeightMap crop_surface(const HeightMap& map, double x0, double y0, double x1, double y1) {
  map.validate();
  const auto window = [&] {
    std::ostringstream o;
    o << "crop window x " << x0 << " to " << x1 << " mm, y " << y0 << " to " << y1 << " mm";
    return o.str();
  };
  if (!(x1 > x0) || !(y1 > y0) || !std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) ||
      !std::isfinite(y1))
    throw Error(ErrorCode::kInvalidArgument, window() + ": must be finite with x1 > x0 and y1 > y0");
  const double p = map.pixel_mm;
  // Sample indices of the map's grid whose centres lie in the window (may run past the map).
  const int i0 = static_cast<int>(std::ceil((x0 - map.origin_x_mm) / p - 0.5 - 1e-9));
  const int i1 = static_cast<int>(std::floor((x1 - map.origin_x_mm) / p - 0.5 + 1e-9));
  const int j0 = static_cast<int>(std::ceil((y0 - map.origin_y_mm) / p - 0.5 - 1e-9));
  const int j1 = static_cast<int>(std::floor((y1 - map.origin_y_mm) / p - 0.5 + 1e-9));
  if (i0 > std::min(i1, map.nx - 1) || std::max(i0, 0) > i1 || j0 > std::min(j1, map.ny - 1) ||
      std::max(j0, 0) > j1) {
    std::ostringstream o;
    o << window() << " holds no sample of the surface (x " << map.origin_x_mm << " to "
      << map.origin_x_mm + map.width_mm() << " mm, y " << map.origin_y_mm << " to "
      << map.origin_y_mm + map.height_mm() << " mm)";
    throw Error(ErrorCode::kInvalidArgument, o.str());
  }
  // Outside the map the design is its lowest level (the floor the mill clears to around it).
  const float floor = map.z_range().first;
  HeightMap out(i1 - i0 + 1, j1 - j0 + 1, p, map.origin_x_mm + i0 * p, map.origin_y_mm + j0 * p, floor);
  for (int j = std::max(j0, 0); j <= std::min(j1, map.ny - 1); ++j)
    for (int i = std::max(i0, 0); i <= std::min(i1, map.nx - 1); ++i) out.at(i - i0, j - j0) = map.at(i, j);
  return out;
}

Surface load_surface(const std::string& path, double stl_pixel_mm, double lens_pixel_mm) {
  const std::string ext = lower_ext(path);
  Surface s;
  s.source = path;
  if (ext == ".stl") {
    const auto tris = read_stl(path);
    check_manifold(tris, "'" + path + "'");
    s.map = rasterise_stl(tris, stl_pixel_mm);
  } else if (ext == ".exr") {
    s.map = read_heightmap(path);
  } else if (ext == ".json") {
    const nlohmann::json j = read_json_file(path);
    check_header(j, path, "appfab.lens", kLensFormatVersion);  // as the lens reader checks it
    const auto hm = std::filesystem::path(path).parent_path() / JsonField(j, path)["heightmap"].text();
    s.map = read_heightmap(hm.string());
    s.source = hm.string();
    require(lens_pixel_mm > 0, "lens_pixel_mm", lens_pixel_mm, "must be > 0");
    if (s.map.pixel_mm > lens_pixel_mm * (1 + 1e-9) && s.map.nx >= 2 && s.map.ny >= 2)
      s.map = refine_triangulated(s.map, static_cast<int>(std::ceil(s.map.pixel_mm / lens_pixel_mm - 1e-9)));
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "'" + path + "': unknown surface file type '" + ext + "' (expected lens.json, .exr or .stl)");
  }
  s.map.validate();
  return s;
}

}  // namespace appfab::cam
