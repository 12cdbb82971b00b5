#include "appfab/cam/cusp_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "appfab/core/error.h"

namespace appfab::cam {

ReachEnvelope reach_envelope(const DropCutter& dc) {
  const HeightMap& m = dc.map();
  const Tool& t = dc.tool();
  const double p = m.pixel_mm, R = t.radius_mm();
  ReachEnvelope re;
  re.nx = m.nx, re.ny = m.ny, re.K = static_cast<int>(std::ceil(R / p));
  const int K = re.K, W = m.nx + 2 * K, H = m.ny + 2 * K;
  re.tip.resize(static_cast<std::size_t>(W) * H);
  for (int j = -K; j < m.ny + K; ++j) {
    const auto row = dc.line_x(m.y_mm(j), -K, m.nx + K - 1);
    for (int i = 0; i < W; ++i) re.tip[static_cast<std::size_t>(j + K) * W + i] = static_cast<float>(row[i]);
  }
  re.env.assign(static_cast<std::size_t>(m.nx) * m.ny, std::numeric_limits<float>::infinity());
  for (int dj = -K; dj <= K; ++dj)
    for (int di = -K; di <= K; ++di) {
      const double r = std::hypot(di * p, dj * p);
      if (r > R) continue;
      const float k = static_cast<float>(t.profile_mm(r));
      for (int j = 0; j < m.ny; ++j) {
        const float* src = re.tip.data() + static_cast<std::size_t>(j + K + dj) * W + K + di;
        float* dst = re.env.data() + static_cast<std::size_t>(j) * m.nx;
        for (int i = 0; i < m.nx; ++i) dst[i] = std::min(dst[i], src[i] + k);
      }
    }
  return re;
}

namespace {

std::vector<float> transposed(const std::vector<float>& a, int cols, int rows) {
  std::vector<float> b(a.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      b[static_cast<std::size_t>(c) * rows + r] = a[static_cast<std::size_t>(r) * cols + c];
  return b;
}

}  // namespace

CuspEstimate::CuspEstimate(const DropCutter& dc, const ReachEnvelope& reach)
    : dc_(dc),
      reach_(reach),
      cut_(reach.env.size(), std::numeric_limits<float>::infinity()),
      env_(reach.env) {
  require(reach.nx == dc.map().nx && reach.ny == dc.map().ny, "reach envelope size", reach.nx,
          "must match the drop-cutter's map");
}

void CuspEstimate::set_layout(bool along_x) {
  if (rows_x_ == along_x) return;
  const int cols = rows_x_ ? reach_.nx : reach_.ny, rows = rows_x_ ? reach_.ny : reach_.nx;
  cut_ = transposed(cut_, cols, rows);
  env_ = transposed(env_, cols, rows);
  rows_x_ = along_x;
}

void CuspEstimate::add(bool along_x, const RasterLine& line) {
  set_layout(along_x);
  const HeightMap& m = dc_.map();
  const double p = m.pixel_mm, R = dc_.tool().radius_mm();
  require(std::abs(line.shift_mm) < p, "raster line shift_mm", line.shift_mm,
          "must be smaller than the pixel");
  const int nu = along_x ? m.nx : m.ny, nv = along_x ? m.ny : m.nx;
  const double origin_u = along_x ? m.origin_x_mm : m.origin_y_mm;
  const double origin_v = along_x ? m.origin_y_mm : m.origin_x_mm;
  const int n = static_cast<int>(line.tip_mm.size());
  if (n == 0) return;
  lines_.push_back({along_x, line.across_mm, origin_u + (line.k0 + 0.5) * p + line.shift_mm,
                    origin_u + (line.k0 + n - 0.5) * p + line.shift_mm});
  const Profile profile = dc_.tool().profile();
  const int K = static_cast<int>(std::ceil(R / p)) + 1;
  const double vc = (line.across_mm - origin_v) / p - 0.5;  // continuous row index of the line
  const int j_lo = std::max(0, static_cast<int>(std::floor(vc - R / p)) - 1);
  const int j_hi = std::min(nv - 1, static_cast<int>(std::ceil(vc + R / p)) + 1);
  for (int j = j_lo; j <= j_hi; ++j) {
    const double dv = (j - vc) * p;
    if (dv * dv > R * R) continue;
    float* dst = cut_.data() + static_cast<std::size_t>(j) * nu;
    for (int du = -K; du <= K; ++du) {
      // Cell i at u(i), toolpoint k = i + du at u(k) + shift.
      const double du_mm = du * p + line.shift_mm;
      const double d2 = dv * dv + du_mm * du_mm;
      if (d2 > (R - 1e-6) * (R - 1e-6)) continue;  // a cell at R counts as missed (the estimate errs high)
      const float k = static_cast<float>(profile(std::sqrt(d2)));
      const int i0 = std::max(0, line.k0 - du), i1 = std::min(nu - 1, line.k0 + n - 1 - du);
      const float* src = line.tip_mm.data() + (i0 + du - line.k0);
      for (int i = i0; i <= i1; ++i) dst[i] = std::min(dst[i], src[i - i0] + k);
    }
  }
}

double CuspEstimate::max_excess_mm() const {
  double worst = 0;
  for (std::size_t c = 0; c < cut_.size(); ++c)
    worst = std::max(worst, static_cast<double>(cut_[c] - env_[c]));
  return worst;
}

std::vector<FillSegment> CuspEstimate::fills(bool along_x, double limit_mm,
                                             const std::function<double(double)>& snap_across) {
  set_layout(along_x);
  const HeightMap& m = dc_.map();
  const double p = m.pixel_mm, R = dc_.tool().radius_mm();
  const int K = reach_.K;
  const Profile profile = dc_.tool().profile();
  // The profile over the tip grid's offsets within R.
  const int KW = 2 * K + 1;
  std::vector<float> kern(static_cast<std::size_t>(KW) * KW, std::numeric_limits<float>::infinity());
  for (int dj = -K; dj <= K; ++dj)
    for (int di = -K; di <= K; ++di) {
      const double r = std::hypot(di * p, dj * p);
      if (r <= R)
        kern[static_cast<std::size_t>(dj + K) * KW + di + K] = static_cast<float>(dc_.tool().profile_mm(r));
    }
  const int nu = along_x ? m.nx : m.ny, nv = along_x ? m.ny : m.nx;
  struct Want {
    double across, u;
  };
  std::vector<Want> want;
  for (int b = 0; b < nv; ++b)
    for (int a = 0; a < nu; ++a) {
      const std::size_t c = static_cast<std::size_t>(b) * nu + a;
      if (!(cut_[c] - env_[c] > limit_mm)) continue;
      const int i = along_x ? a : b, j = along_x ? b : a;
      // The tool position that gives env at this cell (the nearest of equal ones).
      float best = std::numeric_limits<float>::infinity();
      int bi = i, bj = j, br2 = 0;
      for (int dj = -K; dj <= K; ++dj)
        for (int di = -K; di <= K; ++di) {
          const float k = kern[static_cast<std::size_t>(dj + K) * KW + di + K];
          if (!std::isfinite(k)) continue;
          const float v = reach_.tip_at(i + di, j + dj) + k;
          const int r2 = di * di + dj * dj;
          if (v < best - 1e-6f || (v <= best + 1e-6f && r2 < br2))
            best = v, bi = i + di, bj = j + dj, br2 = r2;
        }
      // That sample may stand on the edge of a strip narrower than a pixel (past a wall taller than
      // the cutting part the strip where the tool reaches the foot ends at R from the wall's top):
      // positions up to half a pixel across from it, on the output grid, are tried as well, as the
      // estimate counts them (within R less 1 nm), and the lowest taken.
      const double cu = along_x ? m.x_mm(bi) : m.y_mm(bj), cv = along_x ? m.y_mm(bj) : m.x_mm(bi);
      const double xu = along_x ? m.x_mm(i) : m.y_mm(j), xv = along_x ? m.y_mm(j) : m.x_mm(i);
      double best_v = snap_across(cv), best_z = std::numeric_limits<double>::infinity();
      for (const double f : {0.0, -0.25, 0.25, -0.5, 0.5}) {
        const double v = snap_across(cv + f * p);
        const double r = std::hypot(cu - xu, v - xv);
        if (r > R - 1e-6) continue;
        const double z = (along_x ? dc_.tip_at(cu, v) : dc_.tip_at(v, cu)) + profile(r);
        if (z < best_z - 1e-9) best_z = z, best_v = v;
      }
      want.push_back({best_v, cu});
    }
  std::sort(want.begin(), want.end(), [](const Want& x, const Want& y) {
    return x.across < y.across || (x.across == y.across && x.u < y.u);
  });
  // Segments through the wanted positions (merged within R), less those a line added before
  // already passes through (to a sample), widened by half the tool radius.
  std::vector<FillSegment> raw;
  for (const Want& w : want) {
    if (!raw.empty() && raw.back().across_mm == w.across && w.u <= raw.back().u1_mm + R) {
      raw.back().u1_mm = std::max(raw.back().u1_mm, w.u);
      continue;
    }
    raw.push_back({w.across, w.u, w.u});
  }
  std::vector<FillSegment> out;
  for (const FillSegment& s : raw) {
    const bool covered = std::any_of(lines_.begin(), lines_.end(), [&](const Covered& l) {
      return l.along_x == along_x && std::abs(l.across_mm - s.across_mm) < 1e-9 && l.u0_mm <= s.u0_mm + p &&
             l.u1_mm >= s.u1_mm - p;
    });
    if (!covered) out.push_back({s.across_mm, s.u0_mm - 0.5 * R, s.u1_mm + 0.5 * R});
  }
  return out;
}

}  // namespace appfab::cam
