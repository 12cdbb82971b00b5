// The mill-aware design mode: the lens surface opened by the (widened) V-bit, spec §4.5–§4.6.
#include "appfab/lens/mill_mode.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "appfab/core/error.h"

namespace appfab::lens {

void MillOptions::validate() const {
  require(std::isfinite(tool_angle_deg) && tool_angle_deg > 0 && tool_angle_deg < 180, "tool_angle_deg",
          tool_angle_deg, "must be in (0, 180)");
  require(std::isfinite(tool_tip_flat_mm) && tool_tip_flat_mm >= 0, "tool_tip_flat_mm", tool_tip_flat_mm,
          "must be >= 0");
  require(std::isfinite(angle_margin_deg) && angle_margin_deg >= 0 && design_half_angle_deg() < 89,
          "angle_margin_deg", angle_margin_deg, "must be >= 0 with half-angle + margin < 89 degrees");
  require(std::isfinite(flat_margin_mm) && flat_margin_mm >= 0, "flat_margin_mm", flat_margin_mm,
          "must be >= 0");
  require(std::isfinite(max_pitch_mm) && max_pitch_mm > 0, "max_pitch_mm", max_pitch_mm, "must be > 0");
}

int mill_samples_per_facet(const LensSetup& setup, const MillOptions& options) {
  options.validate();
  const int q = static_cast<int>(std::ceil(setup.facet_mm() / options.max_pitch_mm - 1e-9));
  return std::clamp(q, std::max(2, setup.microfacets), 64);
}

namespace {

// g(t) = max_q f(q) − w·cheb(q, t) (sign = +1), or min_q f(q) + w·cheb(q, t) (sign = −1): the forward
// and backward raster passes of the 8-neighbour chamfer (exact for the chessboard distance).
void chamfer(std::vector<double>* f, int S, double w, int sign) {
  auto at = [&](int a, int b) -> double& { return (*f)[static_cast<std::size_t>(b) * S + a]; };
  auto relax = [&](double& cur, double nb) {
    const double cand = nb - sign * w;
    if (sign > 0 ? cand > cur : cand < cur) cur = cand;
  };
  for (int b = 0; b < S; ++b)
    for (int a = 0; a < S; ++a) {
      double& c = at(a, b);
      if (a > 0) relax(c, at(a - 1, b));
      if (b > 0) {
        relax(c, at(a, b - 1));
        if (a > 0) relax(c, at(a - 1, b - 1));
        if (a + 1 < S) relax(c, at(a + 1, b - 1));
      }
    }
  for (int b = S - 1; b >= 0; --b)
    for (int a = S - 1; a >= 0; --a) {
      double& c = at(a, b);
      if (a + 1 < S) relax(c, at(a + 1, b));
      if (b + 1 < S) {
        relax(c, at(a, b + 1));
        if (a + 1 < S) relax(c, at(a + 1, b + 1));
        if (a > 0) relax(c, at(a - 1, b + 1));
      }
    }
}

// Flat max (sign +1) or min (−1) over the grid points within radius_px of each point.
std::vector<double> flat_disc(const std::vector<double>& f, int S, double radius_px, int sign) {
  const int R = static_cast<int>(std::floor(radius_px));
  std::vector<double> g(f.size());
  for (int b = 0; b < S; ++b)
    for (int a = 0; a < S; ++a) {
      double best = f[static_cast<std::size_t>(b) * S + a];
      for (int db = -R; db <= R; ++db)
        for (int da = -R; da <= R; ++da) {
          if (da * da + db * db > radius_px * radius_px) continue;
          const int aa = a + da, bb = b + db;
          if (aa < 0 || bb < 0 || aa >= S || bb >= S) continue;
          const double v = f[static_cast<std::size_t>(bb) * S + aa];
          best = sign > 0 ? std::max(best, v) : std::min(best, v);
        }
      g[static_cast<std::size_t>(b) * S + a] = best;
    }
  return g;
}

}  // namespace

LensSurface mill_surface(const LensSurface& surface, const MillOptions& options, MillSummary* summary) {
  options.validate();
  const int S = surface.samples, q = surface.per_facet;
  require(S >= 2 && surface.z_mm.size() == static_cast<std::size_t>(S) * S, "mill_surface: an empty surface");
  require(std::abs(surface.transition_fraction * q - 1.0) < 1e-9,
          "mill_surface: the surface must be a regular grid (transition_fraction = 1/samples_per_facet)");
  const double pitch = surface.setup.lens_mm / S;
  const double slope = 1.0 / std::tan(options.design_half_angle_deg() * std::numbers::pi / 180.0);
  const double rho_px = 0.5 * (options.tool_tip_flat_mm + options.flat_margin_mm) / pitch;
  std::vector<double> f(surface.z_mm.begin(), surface.z_mm.end());
  std::vector<double> tip = flat_disc(f, S, rho_px, +1);          // dilation by the flat ...
  chamfer(&tip, S, slope * pitch, +1);                            // ... then by the L∞ cone
  chamfer(&tip, S, slope * pitch, -1);                            // erosion: the cone ...
  const std::vector<double> env = flat_disc(tip, S, rho_px, -1);  // ... then the flat
  LensSurface out = surface;
  long raised = 0;
  double max_fill = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double z = std::max(env[k], f[k]);  // ≥ f in exact arithmetic; guard the rounding
    max_fill = std::max(max_fill, z - f[k]);
    if (z - f[k] > 1e-3) ++raised;
    out.z_mm[k] = static_cast<float>(z);
  }
  if (summary) {
    summary->max_fill_mm = max_fill;
    summary->raised_fraction = static_cast<double>(raised) / f.size();
    summary->max_slope_deg = out.max_slope_deg();
  }
  return out;
}

}  // namespace appfab::lens
