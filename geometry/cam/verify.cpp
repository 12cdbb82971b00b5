// The verifier shares no geometry with the generator (toolpath.cpp, dropcutter.cpp, post.cpp): it
// has its own move parsers, its own tool geometry and its own material-removal simulation. The
// files' data it reads as their writers define them: the set-up through post.h's reader, the
// V-bit's default diameter through tool.h's.
#include "appfab/cam/verify.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "appfab/cam/post.h"
#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/core/progress.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/io/png.h"
#include "toolpath_internal.h"

namespace appfab::cam {

// ---------------------------------------------------------------------------------------------
double VerifierTool::height_at(double r) const {
  if (r > radius_mm) return std::numeric_limits<double>::infinity();
  switch (shape) {
    case Shape::kBall: return radius_mm - std::sqrt(std::max(0.0, radius_mm * radius_mm - r * r));
    case Shape::kVBit: return r <= tip_radius_mm ? 0.0 : (r - tip_radius_mm) * cone_slope;
    case Shape::kFlat: break;
  }
  return 0.0;
}

double VerifierTool::reach_mm(double dz_mm) const {
  if (dz_mm <= 0) return -1.0;  // the tool surface is nowhere below the tip
  switch (shape) {
    case Shape::kBall: return dz_mm >= radius_mm ? radius_mm : std::sqrt(dz_mm * (2 * radius_mm - dz_mm));
    case Shape::kVBit: return std::min(radius_mm, tip_radius_mm + dz_mm / cone_slope);
    case Shape::kFlat: break;
  }
  return radius_mm;
}

VerifierTool verifier_tool(const std::string& spec) {
  std::vector<std::string> f;
  std::stringstream ss(spec);
  std::string part;
  while (std::getline(ss, part, ':')) f.push_back(part);
  auto val = [&](std::size_t i) {
    return parse_toolpath_number(i < f.size() ? f[i] : "", "tool '" + spec + "'", 0);
  };
  VerifierTool t;
  if (!f.empty() && f[0] == "flat" && f.size() == 2) {
    t.shape = VerifierTool::Shape::kFlat, t.radius_mm = 0.5 * val(1);
  } else if (!f.empty() && f[0] == "ball" && f.size() == 2) {
    t.shape = VerifierTool::Shape::kBall, t.radius_mm = 0.5 * val(1);
  } else if (!f.empty() && f[0] == "vbit" && (f.size() == 3 || f.size() == 4)) {
    t.shape = VerifierTool::Shape::kVBit;
    const double angle = val(1);
    if (!(angle > 0 && angle < 180))
      throw Error(ErrorCode::kInvalidArgument, "tool '" + spec + "': angle must be in (0, 180)");
    t.cone_slope = 1.0 / std::tan(0.5 * angle * std::numbers::pi / 180.0);
    t.tip_radius_mm = 0.5 * val(2);
    if (f.size() == 4) {
      t.radius_mm = 0.5 * val(3);
    } else {
      t.radius_mm = 0.5 * default_vbit_diameter_mm();  // data/cam/tools.json, as parse_tool reads it
    }
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "tool '" + spec + "': expected vbit:<deg>:<tip mm>[:<diameter mm>], ball:<mm> or flat:<mm>");
  }
  if (!(t.radius_mm > 0) || t.tip_radius_mm < 0 || t.tip_radius_mm >= t.radius_mm)
    throw Error(ErrorCode::kInvalidArgument, "tool '" + spec + "': bad dimensions");
  if (t.shape == VerifierTool::Shape::kVBit)
    t.cutting_length_mm = (t.radius_mm - t.tip_radius_mm) * t.cone_slope;  // the cone
  return t;
}

namespace {

// Lowest height of the tool surface over the point (px, py) while the tip moves linearly from a
// to b. f(t) = z(t) + h(d(t)) is convex in t (h convex and non-decreasing, d convex, z linear), so
// the minimum over the interval where d <= R is found by golden-section search.
double swept_min(const VerifierTool& tool, double ax, double ay, double az, double bx, double by, double bz,
                 double px, double py) {
  const double R = tool.radius_mm;
  const double dx = bx - ax, dy = by - ay, ex = ax - px, ey = ay - py;
  const double a = dx * dx + dy * dy, b = 2 * (ex * dx + ey * dy), c = ex * ex + ey * ey;
  const double inf = std::numeric_limits<double>::infinity();
  double lo = 0, hi = 1;
  if (a < 1e-18) {
    if (c > R * R) return inf;
    return std::min(az, bz) + tool.height_at(std::sqrt(c));
  }
  const double disc = b * b - 4 * a * (c - R * R);
  if (disc < 0) return inf;
  const double sq = std::sqrt(disc);
  lo = std::max(0.0, (-b - sq) / (2 * a));
  hi = std::min(1.0, (-b + sq) / (2 * a));
  if (lo > hi) return inf;
  auto f = [&](double t) {
    const double d = std::sqrt(std::max(0.0, a * t * t + b * t + c));
    return az + t * (bz - az) + tool.height_at(std::min(d, R));
  };
  if (az == bz) return f(std::clamp(-b / (2 * a), lo, hi));  // h non-decreasing: nearest point
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double t1 = hi - g * (hi - lo), t2 = lo + g * (hi - lo);
  double f1 = f(t1), f2 = f(t2);
  for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
    if (f1 <= f2) {
      hi = t2, t2 = t1, f2 = f1;
      t1 = hi - g * (hi - lo), f1 = f(t1);
    } else {
      lo = t1, t1 = t2, f1 = f2;
      t2 = lo + g * (hi - lo), f2 = f(t2);
    }
  }
  return std::min({f1, f2, f(lo), f(hi)});
}

// The stock top (a height map) with the maxima of its 8 x 8-cell blocks and of its 64 x 64-cell
// super-blocks. A cut marks the blocks it lowered stale; a query recomputes stale maxima, so every
// maximum read is the exact maximum of the cells under it. They only serve to skip cells a move
// cannot reach: the cells themselves are always compared exactly.
class DexelStock {
 public:
  static constexpr int kB = 8, kS = 8;  // cells per block side, blocks per super-block side
  explicit DexelStock(HeightMap& m)
      : m_(m),
        bnx_((m.nx + kB - 1) / kB),
        bny_((m.ny + kB - 1) / kB),
        snx_((bnx_ + kS - 1) / kS),
        sny_((bny_ + kS - 1) / kS),
        bmax_(static_cast<std::size_t>(bnx_) * bny_),
        smax_(static_cast<std::size_t>(snx_) * sny_),
        bstale_(bmax_.size(), 1),
        sstale_(smax_.size(), 1) {}
  int nx() const { return m_.nx; }
  int ny() const { return m_.ny; }
  float& cell(int i, int j) { return m_.at(i, j); }
  void lowered(int i, int j) {
    bstale_[static_cast<std::size_t>(j / kB) * bnx_ + i / kB] = 1;
    sstale_[static_cast<std::size_t>(j / (kB * kS)) * snx_ + i / (kB * kS)] = 1;
  }
  int blocks_x() const { return bnx_; }
  int blocks_y() const { return bny_; }
  float block_max(int bi, int bj) {
    const std::size_t k = static_cast<std::size_t>(bj) * bnx_ + bi;
    if (bstale_[k]) {
      float v = -std::numeric_limits<float>::infinity();
      for (int j = bj * kB; j < std::min(m_.ny, (bj + 1) * kB); ++j)
        for (int i = bi * kB; i < std::min(m_.nx, (bi + 1) * kB); ++i) v = std::max(v, m_.at(i, j));
      bmax_[k] = v, bstale_[k] = 0;
    }
    return bmax_[k];
  }
  // The maximum over the super-blocks that meet the cell range [i0, i1] x [j0, j1] (an upper bound
  // of the stock there).
  float region_max(int i0, int i1, int j0, int j1) {
    float v = -std::numeric_limits<float>::infinity();
    for (int sj = j0 / (kB * kS); sj <= j1 / (kB * kS); ++sj)
      for (int si = i0 / (kB * kS); si <= i1 / (kB * kS); ++si) {
        const std::size_t k = static_cast<std::size_t>(sj) * snx_ + si;
        if (sstale_[k]) {
          float w = -std::numeric_limits<float>::infinity();
          for (int bj = sj * kS; bj < std::min(bny_, (sj + 1) * kS); ++bj)
            for (int bi = si * kS; bi < std::min(bnx_, (si + 1) * kS); ++bi)
              w = std::max(w, block_max(bi, bj));
          smax_[k] = w, sstale_[k] = 0;
        }
        v = std::max(v, smax_[k]);
      }
    return v;
  }

 private:
  HeightMap& m_;
  int bnx_, bny_, snx_, sny_;
  std::vector<float> bmax_, smax_;
  std::vector<char> bstale_, sstale_;
};

// Distance in XY from (px, py) to the segment a-b.
double segment_distance(double ax, double ay, double bx, double by, double px, double py) {
  const double dx = bx - ax, dy = by - ay, a = dx * dx + dy * dy;
  double t = a > 1e-18 ? ((px - ax) * dx + (py - ay) * dy) / a : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(ax + t * dx - px, ay + t * dy - py);
}

// Margin (mm) by which a lower bound of the tool surface must clear the stock before a cell or
// block is skipped: far above the rounding of the bounds, far below any figure reported.
constexpr double kSkipMargin_mm = 1e-9;

// Sweeps the tool along a -> b through the stock: every cell keeps min(stock, swept_min). Returns
// the deepest cut (stock - swept_min over the cells lowered; 0 when none). brute: evaluate every
// cell within the tool's radius (the reference); otherwise skip, exactly, the super-blocks, blocks
// and cells whose stock the tool's lowest possible surface there, zlow + h(distance to the
// segment), does not reach; the cells evaluated and the result are the same.
// The lowest tip height of the move a -> b while (px, py) is within r of the tool axis.
double lowest_tip_within(double r, double ax, double ay, double az, double bx, double by, double bz,
                         double px, double py) {
  const double dx = bx - ax, dy = by - ay, ex = ax - px, ey = ay - py;
  const double a = dx * dx + dy * dy, b = 2 * (ex * dx + ey * dy), c = ex * ex + ey * ey;
  if (a < 1e-18) return std::min(az, bz);
  const double sq = std::sqrt(std::max(0.0, b * b - 4 * a * (c - r * r)));
  const double lo = std::clamp((-b - sq) / (2 * a), 0.0, 1.0), hi = std::clamp((-b + sq) / (2 * a), 0.0, 1.0);
  return std::min(az + lo * (bz - az), az + hi * (bz - az));
}

struct SweepResult {
  double depth_mm = 0;                // deepest cut
  double rub_mm = 0;                  // deepest material met above the cutting length (the shank's part)
  double rub_x_mm = 0, rub_y_mm = 0;  // where (the design's frame)
};

SweepResult sweep(DexelStock& st, const HeightMap& grid, const VerifierTool& tool, double ax, double ay,
                  double az, double bx, double by, double bz, bool brute) {
  const double p = grid.pixel_mm, gx0 = grid.origin_x_mm, gy0 = grid.origin_y_mm;
  const double zlow = std::min(az, bz);
  auto range = [&](double r, int& i0, int& i1, int& j0, int& j1) {
    i0 = std::max(0, static_cast<int>(std::floor((std::min(ax, bx) - r - gx0) / p - 0.5)));
    i1 = std::min(st.nx() - 1, static_cast<int>(std::ceil((std::max(ax, bx) + r - gx0) / p - 0.5)));
    j0 = std::max(0, static_cast<int>(std::floor((std::min(ay, by) - r - gy0) / p - 0.5)));
    j1 = std::min(st.ny() - 1, static_cast<int>(std::ceil((std::max(ay, by) + r - gy0) / p - 0.5)));
    return i0 <= i1 && j0 <= j1;
  };
  int i0, i1, j0, j1;
  SweepResult res;
  if (!range(tool.radius_mm, i0, i1, j0, j1)) return res;
  auto visit = [&](int i, int j) {
    float& s = st.cell(i, j);
    if (zlow >= s) return;  // the tool never gets below this cell's material
    const double h = swept_min(tool, ax, ay, az, bx, by, bz, grid.x_mm(i), grid.y_mm(j));
    if (h < s) {
      res.depth_mm = std::max(res.depth_mm, s - h);
      if (s - zlow > tool.cutting_length_mm) {  // maybe above the cutting edges: look exactly
        const double rub =
            s - lowest_tip_within(tool.radius_mm, ax, ay, az, bx, by, bz, grid.x_mm(i), grid.y_mm(j)) -
            tool.cutting_length_mm;
        // Ties go to the lowest (y, x): the same cell whatever order the cells are visited in.
        const double x = grid.x_mm(i), y = grid.y_mm(j);
        if (rub > res.rub_mm ||
            (rub == res.rub_mm && rub > 0 && (y < res.rub_y_mm || (y == res.rub_y_mm && x < res.rub_x_mm))))
          res.rub_mm = rub, res.rub_x_mm = x, res.rub_y_mm = y;
      }
      s = static_cast<float>(h);
      st.lowered(i, j);
    }
  };
  if (brute) {
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) visit(i, j);
    return res;
  }
  // The tool reaches no material farther than reach(max stock - zlow) from the segment.
  const double top = st.region_max(i0, i1, j0, j1);
  const double r = tool.reach_mm(top - zlow + kSkipMargin_mm);
  if (r < 0 || !range(r, i0, i1, j0, j1)) return res;
  constexpr int B = DexelStock::kB;
  const double half_diag = std::sqrt(0.5) * (B - 1) * p;
  for (int bj = j0 / B; bj <= j1 / B; ++bj)
    for (int bi = i0 / B; bi <= i1 / B; ++bi) {
      const double bm = st.block_max(bi, bj);
      if (zlow >= bm) continue;
      const double cx = gx0 + (bi * B + 0.5 * B) * p, cy = gy0 + (bj * B + 0.5 * B) * p;
      const double dmin = segment_distance(ax, ay, bx, by, cx, cy) - half_diag;
      if (dmin > 0 && zlow + tool.height_at(dmin) >= bm + kSkipMargin_mm) continue;
      for (int j = std::max(j0, bj * B); j <= std::min(j1, bj * B + B - 1); ++j)
        for (int i = std::max(i0, bi * B); i <= std::min(i1, bi * B + B - 1); ++i) {
          const float s = st.cell(i, j);
          if (zlow >= s) continue;
          const double d = segment_distance(ax, ay, bx, by, grid.x_mm(i), grid.y_mm(j));
          if (zlow + tool.height_at(d) >= s + kSkipMargin_mm) continue;
          visit(i, j);
        }
    }
  return res;
}

// The set-up of a G-code file from its "(appfab-setup key=json)" header comments (post.cpp writes
// them), named "appfab-setup.<key>" in messages; std::nullopt when the file has none.
std::optional<Setup> setup_from_comments(const std::string& path, const std::string& text) {
  nlohmann::json j = nlohmann::json::object();
  std::size_t pos = 0;
  const std::string tag = "(appfab-setup ";
  while ((pos = text.find(tag, pos)) != std::string::npos) {
    const std::size_t end = text.find(')', pos);
    if (end == std::string::npos) break;
    const std::string kv = text.substr(pos + tag.size(), end - pos - tag.size());
    const std::size_t eq = kv.find('=');
    if (eq != std::string::npos) {
      check_json_depth(kv.substr(eq + 1), path);
      const auto v = nlohmann::json::parse(kv.substr(eq + 1), nullptr, false);
      if (v.is_discarded())
        json_field_error(path, "appfab-setup." + kv.substr(0, eq),
                         "'" + kv.substr(eq + 1) + "' is not a JSON value");
      j[kv.substr(0, eq)] = v;
    }
    pos = end;
  }
  if (j.empty()) return std::nullopt;
  return setup_from_json(JsonField(j, path, "appfab-setup"));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
namespace {

// out(i, j) = max (or min) of in over the square |di|, |dj| <= k (separable; cells beyond the
// array are ignored).
std::vector<float> square_extreme(const std::vector<float>& in, int w, int h, int k, bool take_max) {
  auto pick = [take_max](float a, float b) { return take_max ? std::max(a, b) : std::min(a, b); };
  std::vector<float> tmp(in), out(in.size());
  for (int j = 0; j < h; ++j) {
    const float* src = in.data() + static_cast<std::size_t>(j) * w;
    float* dst = tmp.data() + static_cast<std::size_t>(j) * w;
    for (int d = 1; d <= k; ++d)
      for (int i = 0; i < w; ++i) {
        if (i + d < w) dst[i] = pick(dst[i], src[i + d]);
        if (i - d >= 0) dst[i] = pick(dst[i], src[i - d]);
      }
  }
  out = tmp;
  for (int d = 1; d <= k; ++d)
    for (int j = 0; j < h; ++j) {
      float* dst = out.data() + static_cast<std::size_t>(j) * w;
      if (j + d < h) {
        const float* a = tmp.data() + static_cast<std::size_t>(j + d) * w;
        for (int i = 0; i < w; ++i) dst[i] = pick(dst[i], a[i]);
      }
      if (j - d >= 0) {
        const float* b = tmp.data() + static_cast<std::size_t>(j - d) * w;
        for (int i = 0; i < w; ++i) dst[i] = pick(dst[i], b[i]);
      }
    }
  return out;
}

}  // namespace

HeightMap reachable_surface(const HeightMap& design, const VerifierTool& tool) {
  design.validate();
  const double p = design.pixel_mm;
  const int K = static_cast<int>(std::floor(tool.radius_mm / p + 1e-9));
  struct Offset {
    int di, dj;
    float h;
  };
  std::vector<Offset> offs;
  for (int dj = -K; dj <= K; ++dj)
    for (int di = -K; di <= K; ++di) {
      const double r = std::hypot(di * p, dj * p);
      if (r <= tool.radius_mm) offs.push_back({di, dj, static_cast<float>(tool.height_at(r))});
    }
  // Lowest profile first: a search stops at the first offset that cannot change its result.
  std::stable_sort(offs.begin(), offs.end(), [](const Offset& a, const Offset& b) { return a.h < b.h; });
  const float floor_z = design.z_range().first;
  // The design padded by 2K (the floor outside), the tips padded by K.
  const int P = 2 * K, dw = design.nx + 2 * P, dh = design.ny + 2 * P;
  std::vector<float> dz(static_cast<std::size_t>(dw) * dh, floor_z);
  for (int j = 0; j < design.ny; ++j)
    std::copy_n(design.z_mm.data() + static_cast<std::size_t>(j) * design.nx, design.nx,
                dz.data() + static_cast<std::size_t>(j + P) * dw + P);
  const std::vector<float> dmax = square_extreme(dz, dw, dh, K, true);
  // tip(t) = max over q within R of design(q) - h(|q - t|): the drop-cutter at every sample.
  const int tw = design.nx + 2 * K, th = design.ny + 2 * K;
  std::vector<float> tip(static_cast<std::size_t>(tw) * th);
  for (int tj = 0; tj < th; ++tj)
    for (int ti = 0; ti < tw; ++ti) {
      const std::size_t c = static_cast<std::size_t>(tj + K) * dw + (ti + K);
      float best = dz[c];
      const float top = dmax[c];
      for (const Offset& o : offs) {
        if (o.h >= top - best) break;
        best = std::max(best, dz[c + static_cast<std::ptrdiff_t>(o.dj) * dw + o.di] - o.h);
      }
      tip[static_cast<std::size_t>(tj) * tw + ti] = best;
    }
  const std::vector<float> tmin = square_extreme(tip, tw, th, K, false);
  // env(c) = min over tips t within R of tip(t) + h(|c - t|).
  HeightMap env = design;
  for (int j = 0; j < design.ny; ++j)
    for (int i = 0; i < design.nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j + K) * tw + (i + K);
      float best = tip[c];
      const float low = tmin[c];
      for (const Offset& o : offs) {
        if (o.h >= best - low) break;
        best = std::min(best, tip[c + static_cast<std::ptrdiff_t>(o.dj) * tw + o.di] + o.h);
      }
      env.at(i, j) = best;
    }
  return env;
}

void VerifyOptions::validate() const {
  require(std::isfinite(gouge_tol_mm) && gouge_tol_mm >= 0, "gouge_tol_mm", gouge_tol_mm,
          "must be a finite number >= 0");
  require(std::isfinite(rapid_tol_mm) && rapid_tol_mm >= 0, "rapid_tol_mm", rapid_tol_mm,
          "must be a finite number >= 0");
  require(std::isfinite(unreached_tol_mm) && unreached_tol_mm >= 0, "unreached_tol_mm", unreached_tol_mm,
          "must be a finite number >= 0");
  require(max_violations_listed >= 0, "max_violations_listed", max_violations_listed, "must be >= 0");
}

VerifyReport verify_toolpath(const std::string& path, const Machine& machine,
                             const std::vector<std::string>& tool_specs, const HeightMap& design,
                             const VerifyOptions& opt) {
  opt.validate();
  design.validate();
  if (tool_specs.empty()) throw Error(ErrorCode::kInvalidArgument, "verify: no tool given");
  std::vector<VerifierTool> tools;
  for (const auto& t : tool_specs) tools.push_back(verifier_tool(t));
  const std::string text = read_file(path);
  std::string head = text.substr(0, 64);
  const bool is_rml = head.find("^IN") != std::string::npos || head.find("^PA") != std::string::npos ||
                      (head.find('G') == std::string::npos && head.find('Z') != std::string::npos &&
                       head.find(';') != std::string::npos && head.find('(') == std::string::npos);
  ProgramEnd end;
  auto moves =
      is_rml ? parse_rml_text(text, "'" + path + "'", &end) : parse_gcode_text(text, "'" + path + "'", &end);
  // The set-up: a G-code file's header, else the summary beside the file (<file>.json, post.h),
  // whose operations the checks below count too. A summary that is there is read whole: a damaged
  // one is an error naming it.
  const std::string side = path + ".json";
  std::optional<SummaryFile> summary;
  if (std::error_code ec; std::filesystem::exists(side, ec)) summary = read_summary(side);
  std::optional<Setup> header;
  if (!is_rml) header = setup_from_comments(path, text);
  if (!header && !summary)
    throw Error(ErrorCode::kNotFound,
                "'" + path + "': no set-up (stock, origin) found: no (appfab-setup ...) header and no '" +
                    side + "'");
  const Setup su = header ? *header : summary->setup;
  if (is_rml)  // RML-1 has no rapid command: moves at the machine's rapid speed are the rapids
    for (auto& m : moves) m.rapid = m.feed_mm_per_s >= machine.rapid_xy_mm_per_s - 1e-9;

  VerifyReport rep;
  auto violation = [&](ViolationKind kind, int line, double value, const std::string& where,
                       const std::string& message) {
    if (static_cast<int>(rep.violations.size()) < opt.max_violations_listed)
      rep.violations.push_back({kind, line, value, where, message});
    ++rep.violation_count;
  };

  // A complete job for this machine: its language, its end as the planner writes it (post.cpp:
  // G-code "M5 / M2", RML-1 "!MC0;" after every operation) and, with a summary beside it, the
  // operations the summary lists. A file cut short fails one of these.
  const Language file_lang = is_rml ? Language::kRml1 : Language::kGcode;
  const auto lang_name = [](Language l) { return l == Language::kRml1 ? std::string("RML-1") : "G-code"; };
  if (file_lang != machine.language)
    violation(ViolationKind::kLanguage, 0, 0, "",
              "'" + path + "' is " + lang_name(file_lang) + "; machine '" + machine.name + "' takes " +
                  lang_name(machine.language) + " only (its profile's 'language')");
  if (!is_rml && !end.program_end)
    violation(ViolationKind::kNoProgramEnd, end.last_line, 0, "",
              "the program does not end: no M2/M30 after line " + std::to_string(end.last_line) +
                  " (a truncated file?)");
  if (end.spindle_on)
    violation(ViolationKind::kSpindleOnAtEnd, end.last_line, 0, "",
              std::string("the job ends with the spindle on (no ") + (is_rml ? "!MC0" : "M5/M2") +
                  " after line " + std::to_string(end.last_line) + "; a truncated file?)");
  if (summary && summary->operations != end.operations)
    violation(ViolationKind::kOperationCount, 0, end.operations, "",
              "the file has " + std::to_string(end.operations) +
                  " operation(s) (spindle starts), its summary '" + side + "' lists " +
                  std::to_string(summary->operations) + " (a truncated file?)");

  // The stock grid: aligned with the design samples, covering the stock footprint.
  const double p = design.pixel_mm;
  const double z_top = su.safe_z_mm - su.stock.safe_clearance_mm, z_bot = z_top - su.stock.z_mm;
  const int kx = static_cast<int>(std::ceil((design.origin_x_mm - su.stock_x0_mm) / p - 1e-9));
  const int ky = static_cast<int>(std::ceil((design.origin_y_mm - su.stock_y0_mm) / p - 1e-9));
  const double gx0 = design.origin_x_mm - kx * p, gy0 = design.origin_y_mm - ky * p;
  const int gnx = static_cast<int>(std::floor((su.stock_x0_mm + su.stock.x_mm - gx0) / p + 1e-9));
  const int gny = static_cast<int>(std::floor((su.stock_y0_mm + su.stock.y_mm - gy0) / p + 1e-9));
  if (gnx < design.nx || gny < design.ny || kx < 0 || ky < 0)
    violation(ViolationKind::kStockCoverage, 0, 0, "",
              "the stock (" + detail::fmt(su.stock.x_mm) + " x " + detail::fmt(su.stock.y_mm) +
                  " mm) does not cover the design");
  HeightMap stock(std::max(1, gnx), std::max(1, gny), p, gx0, gy0, static_cast<float>(z_top));
  DexelStock dexel(stock);
  const double sx1 = su.stock_x0_mm + su.stock.x_mm, sy1 = su.stock_y0_mm + su.stock.y_mm;

  bool have_bounds = false;
  double cx = 0, cy = 0, cz = su.safe_z_mm;  // model frame; the job starts at safe Z
  bool started = false;
  Progress prog("cam verify", moves.size());
  for (const auto& m : moves) {
    ++rep.moves;
    prog.advance();
    const double x = m.x_mm + su.offset_x_mm, y = m.y_mm + su.offset_y_mm, z = m.z_mm + su.offset_z_mm;
    Bounds& bd = rep.bounds_mm;
    if (!have_bounds) bd = {m.x_mm, m.x_mm, m.y_mm, m.y_mm, m.z_mm, m.z_mm}, have_bounds = true;
    bd.x_min = std::min(bd.x_min, m.x_mm), bd.x_max = std::max(bd.x_max, m.x_mm);
    bd.y_min = std::min(bd.y_min, m.y_mm), bd.y_max = std::max(bd.y_max, m.y_mm);
    bd.z_min = std::min(bd.z_min, m.z_mm), bd.z_max = std::max(bd.z_max, m.z_mm);
    if (!started) {  // from where the machine is (unknown XY) straight down: take the first point as given
      cx = x, cy = y;
      started = true;
    }
    const std::string at = "line " + std::to_string(m.line);
    const VerifierTool& tool = tools[std::min<std::size_t>(static_cast<std::size_t>(m.op), tools.size() - 1)];
    const double R = tool.radius_mm;
    if (!m.rapid) {
      ++rep.cutting_moves;
      const double len = std::sqrt((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz));
      const double vz = len > 0 ? m.feed_mm_per_s * std::abs(z - cz) / len : 0;
      rep.max_feed_mm_per_s = std::max(rep.max_feed_mm_per_s, m.feed_mm_per_s);
      if (m.feed_mm_per_s > machine.feed_xy_mm_per_s.max + 1e-9 ||
          m.feed_mm_per_s < machine.feed_xy_mm_per_s.min - 1e-9)
        violation(ViolationKind::kFeed, m.line, m.feed_mm_per_s, "",
                  at + ": feed " + detail::fmt(m.feed_mm_per_s) + " mm/s outside the machine's [" +
                      detail::fmt(machine.feed_xy_mm_per_s.min) + ", " +
                      detail::fmt(machine.feed_xy_mm_per_s.max) + "] mm/s");
      if (vz > machine.feed_z_mm_per_s.max + 1e-9)
        violation(ViolationKind::kZSpeed, m.line, vz, "",
                  at + ": Z speed " + detail::fmt(vz) + " mm/s above the machine's " +
                      detail::fmt(machine.feed_z_mm_per_s.max) + " mm/s");
      if (z < z_top && (std::min(x, cx) - R < su.stock_x0_mm - 1e-6 || std::max(x, cx) + R > sx1 + 1e-6 ||
                        std::min(y, cy) - R < su.stock_y0_mm - 1e-6 || std::max(y, cy) + R > sy1 + 1e-6))
        violation(ViolationKind::kOutsideStock, m.line, 0,
                  "x " + detail::fmt(m.x_mm) + ", y " + detail::fmt(m.y_mm),
                  at + ": the tool leaves the stock footprint below the stock top (x " + detail::fmt(m.x_mm) +
                      ", y " + detail::fmt(m.y_mm) + ")");
      if (z < z_bot - 1e-6)
        violation(ViolationKind::kBelowStock, m.line, m.z_mm, "",
                  at + ": below the stock bottom (z " + detail::fmt(m.z_mm) + ")");
    }
    if (m.spindle_on) {
      rep.max_spindle_rpm = std::max(rep.max_spindle_rpm, m.spindle_rpm);
      if (!machine.spindle_rpm.contains(m.spindle_rpm))
        violation(ViolationKind::kSpindleSpeed, m.line, m.spindle_rpm, "",
                  at + ": spindle " + detail::fmt(m.spindle_rpm) + " rpm outside the machine's range");
    }
    // Material removal.
    const SweepResult cut = sweep(dexel, stock, tool, cx, cy, cz, x, y, z, opt.brute_force);
    const double depth = cut.depth_mm;
    const double worst_rapid = m.rapid ? depth : 0;
    if (cut.rub_mm > opt.rapid_tol_mm)
      violation(ViolationKind::kShankRub, m.line, cut.rub_mm,
                "x " + detail::fmt(cut.rub_x_mm) + ", y " + detail::fmt(cut.rub_y_mm),
                at + ": material " + detail::fmt(cut.rub_mm) + " mm above the tool's cutting length (" +
                    detail::fmt(tool.cutting_length_mm) + " mm) at x " + detail::fmt(cut.rub_x_mm) + ", y " +
                    detail::fmt(cut.rub_y_mm) + " (model frame): the shank rubs");
    const bool cut_without_spindle = !m.rapid && !m.spindle_on && depth > opt.rapid_tol_mm;
    if (worst_rapid > opt.rapid_tol_mm)
      violation(ViolationKind::kRapidCut, m.line, worst_rapid, "",
                at + ": a rapid move cuts " + detail::fmt(worst_rapid) + " mm of material");
    if (cut_without_spindle)
      violation(ViolationKind::kSpindleOff, m.line, depth, "", at + ": cuts material with the spindle off");
    cx = x, cy = y, cz = z;
  }
  prog.finish();
  const Bounds& bd = rep.bounds_mm;
  if (bd.x_max - bd.x_min > machine.work_x_mm + 1e-9 || bd.y_max - bd.y_min > machine.work_y_mm + 1e-9)
    violation(ViolationKind::kWorkArea, 0, 0, "",
              "the moves span " + detail::fmt(bd.x_max - bd.x_min) + " x " +
                  detail::fmt(bd.y_max - bd.y_min) + " mm, more than " + machine.name + "'s work area");
  if (bd.z_max - bd.z_min > machine.z_travel_mm + 1e-9)
    violation(ViolationKind::kZTravel, 0, bd.z_max - bd.z_min, "",
              "the moves span " + detail::fmt(bd.z_max - bd.z_min) + " mm in Z, more than " + machine.name +
                  "'s Z travel of " + detail::fmt(machine.z_travel_mm) + " mm");

  // Machined surface against the design and against the best surface the (last) tool can leave.
  HeightMap env;
  if (opt.reach_analysis) env = reachable_surface(design, tools.back());
  double sum2 = 0;
  const double lowest = -std::numeric_limits<double>::infinity();
  Extremum left{lowest}, over_env{lowest};  // over the footprint's cells, however few
  long n = 0, unreached = 0;
  for (int j = 0; j < design.ny; ++j)
    for (int i = 0; i < design.nx; ++i) {
      const int si = i + kx, sj = j + ky;
      if (si < 0 || sj < 0 || si >= stock.nx || sj >= stock.ny) continue;
      const double d = static_cast<double>(stock.at(si, sj)) - design.at(i, j);
      sum2 += d * d, ++n;
      left.offer(d, design.x_mm(i), design.y_mm(j));
      rep.gouge.offer(-d, design.x_mm(i), design.y_mm(j));
      if (!opt.reach_analysis) continue;
      over_env.offer(static_cast<double>(stock.at(si, sj)) - env.at(i, j), design.x_mm(i), design.y_mm(j));
      const double residual = static_cast<double>(env.at(i, j)) - design.at(i, j);
      if (residual > opt.unreached_tol_mm) ++unreached;
      rep.unreached.offer(residual, design.x_mm(i), design.y_mm(j));
    }
  if (n && opt.reach_analysis) rep.reachable_deviation = over_env;
  rep.unreached_area_mm2 = static_cast<double>(unreached) * p * p;
  if (n) rep.deviation = left;
  rep.rms_deviation_mm = n ? std::sqrt(sum2 / n) : 0;
  if (rep.gouge.mm > opt.gouge_tol_mm)
    violation(ViolationKind::kGouge, 0, rep.gouge.mm,
              "x " + detail::fmt(rep.gouge.x_mm) + ", y " + detail::fmt(rep.gouge.y_mm),
              "gouge of " + detail::fmt(rep.gouge.mm) + " mm below the design at x " +
                  detail::fmt(rep.gouge.x_mm) + ", y " + detail::fmt(rep.gouge.y_mm) + " mm (tolerance " +
                  detail::fmt(opt.gouge_tol_mm) + " mm)");
  rep.machined = std::move(stock);
  return rep;
}

void write_verify_png(const std::string& path, const VerifyReport& rep) {
  const HeightMap& m = rep.machined;
  ImageF img(m.nx, m.ny, 1);
  double lx = -1, ly = 1, lz = 1.5;  // light from the upper left (north-west), above
  const double ln = std::sqrt(lx * lx + ly * ly + lz * lz);
  lx /= ln, ly /= ln, lz /= ln;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const int ia = std::max(0, i - 1), ib = std::min(m.nx - 1, i + 1);
      const int ja = std::max(0, j - 1), jb = std::min(m.ny - 1, j + 1);
      const double gx = (m.at(ib, j) - m.at(ia, j)) / ((ib - ia) * m.pixel_mm + 1e-12);
      const double gy = (m.at(i, jb) - m.at(i, ja)) / ((jb - ja) * m.pixel_mm + 1e-12);
      const double nn = std::sqrt(gx * gx + gy * gy + 1);
      const double shade = std::max(0.0, (-gx * lx - gy * ly + lz) / nn);
      img.at(i, m.ny - 1 - j) = static_cast<float>(0.1 + 0.9 * shade);  // north up
    }
  write_png(path, img, 8);
}

}  // namespace appfab::cam
