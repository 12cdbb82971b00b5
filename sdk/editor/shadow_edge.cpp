#include "appfab/editor/shadow_edge.h"

#include <cmath>

#include "appfab/core/error.h"
#include "appfab/io/png.h"
#include "appfab/optics/qd.h"

namespace appfab::editor {

std::vector<double> Slab::rho() const {
  std::vector<double> out;
  for (const auto& b : bands) out.push_back(b.rho);
  return out;
}

Slab slab_from_mix(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                   const std::vector<double>& c, double thickness_mm) {
  Slab s;
  s.thickness_mm = thickness_mm;
  s.eta = model.eta;
  for (std::size_t b = 0; b < pigments.num_bands(); ++b) {
    const fit::MixedParameters m = pigments.mix(c, b);  // eq. 3.13
    SlabBand band;
    band.centre_nm = pigments.band_centres_nm[b];
    band.albedo = m.albedo();
    band.sigma_t_per_mm = m.sigma_t_per_mm();
    band.rho = model.rho(band.albedo, band.sigma_t_per_mm, thickness_mm);  // eq. 3.2
    s.bands.push_back(band);
  }
  return s;
}

Slab slab_from_fit(const fit::MaterialFit& fit, const fit::ForwardModel& model,
                   const std::optional<std::vector<double>>& measured_rho) {
  if (measured_rho && measured_rho->size() != fit.bands.size())
    throw Error(ErrorCode::kInvalidArgument, "measured rho: " + std::to_string(measured_rho->size()) +
                                                 " values for " + std::to_string(fit.bands.size()) +
                                                 " bands");
  Slab s;
  s.thickness_mm = fit.thickness_mm;
  s.eta = model.eta;
  for (std::size_t b = 0; b < fit.bands.size(); ++b) {
    const fit::BandFit& f = fit.bands[b];
    SlabBand band{f.centre_nm, f.albedo, f.sigma_t_per_mm, 0.0};
    band.rho = measured_rho ? (*measured_rho)[b] : model.rho(f.albedo, f.sigma_t_per_mm, fit.thickness_mm);
    s.bands.push_back(band);
  }
  return s;
}

namespace {

// S(x) at every x of `xs` for one band: Σ wᵢ ½ erfc(x / √(2vᵢ)) / Σ wᵢ (header). Uses S(−x) = 1 − S(x)
// and skips Gaussians with |x|/√(2v) > 6, where erfc < 2e-17.
void edge_shapes(const SlabBand& band, double eta, double thickness_mm, const std::vector<double>& xs,
                 double* out) {
  const optics::QdGaussians<double> g =
      optics::qd_gaussians(band.albedo, band.sigma_t_per_mm, eta, thickness_mm);  // eq. 3.1
  double total = 0.0;
  for (double w : g.weight) total += w;
  if (!(total > 0.0))
    throw Error(ErrorCode::kNumerical, "shadow edge: band " + std::to_string(band.centre_nm) +
                                           " nm: the profile has no exitance (albedo " +
                                           std::to_string(band.albedo) + ")");
  std::vector<double> inv_s(g.weight.size());
  for (std::size_t i = 0; i < inv_s.size(); ++i) inv_s[i] = 1.0 / std::sqrt(2.0 * g.variance_mm2[i]);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double ax = std::abs(xs[k]);
    double leak = 0.0;  // Σ wᵢ ½ erfc(|x|/√(2vᵢ))
    for (std::size_t i = 0; i < inv_s.size(); ++i) {
      const double z = ax * inv_s[i];
      if (z < 6.0) leak += g.weight[i] * 0.5 * std::erfc(z);
    }
    const double s = leak / total;
    out[k] = xs[k] >= 0 ? s : 1.0 - s;
  }
}

}  // namespace

double edge_shape(const SlabBand& band, double eta, double thickness_mm, double x_mm) {
  double s = 0.0;
  edge_shapes(band, eta, thickness_mm, {x_mm}, &s);
  return s;
}

void EdgeOptions::validate() const {
  require(width_px >= 1 && width_px <= 4096, "width_px", width_px, "must be in [1, 4096]");
  require(height_px >= 1 && height_px <= 4096, "height_px", height_px, "must be in [1, 4096]");
  require(std::isfinite(mm_per_px) && mm_per_px > 0, "mm_per_px", mm_per_px, "must be finite and > 0");
}

EdgeImage render_shadow_edge(const Slab& slab, const color::BandColorimeter& colorimeter,
                             const EdgeOptions& options) {
  options.validate();
  const std::size_t nb = slab.bands.size();
  if (nb != colorimeter.num_bands())
    throw Error(ErrorCode::kInvalidArgument, "shadow edge: the slab has " + std::to_string(nb) +
                                                 " bands, the colorimeter " +
                                                 std::to_string(colorimeter.num_bands()));
  EdgeImage img;
  img.width_px = options.width_px;
  img.height_px = options.height_px;
  img.mm_per_px = options.mm_per_px;
  const int w = options.width_px;
  img.x_mm.resize(static_cast<std::size_t>(w));
  for (int i = 0; i < w; ++i) img.x_mm[static_cast<std::size_t>(i)] = (i + 0.5 - 0.5 * w) * options.mm_per_px;
  std::vector<double> shape(static_cast<std::size_t>(w) * nb);
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<double> sb(static_cast<std::size_t>(w));
    edge_shapes(slab.bands[b], slab.eta, slab.thickness_mm, img.x_mm, sb.data());
    for (int i = 0; i < w; ++i) shape[static_cast<std::size_t>(i) * nb + b] = sb[static_cast<std::size_t>(i)];
  }
  img.band_values.assign(static_cast<std::size_t>(w), std::vector<double>(nb));
  img.rgb = Image8(w, options.height_px, 3);
  std::vector<std::array<std::uint8_t, 3>> column(static_cast<std::size_t>(w));
  for (int i = 0; i < w; ++i) {
    auto& v = img.band_values[static_cast<std::size_t>(i)];
    for (std::size_t b = 0; b < nb; ++b)
      v[b] = slab.bands[b].rho * shape[static_cast<std::size_t>(i) * nb + b];
    const color::SrgbColour c = colorimeter.srgb(v);  // reconstruction → XYZ → sRGB
    if (c.clipped) ++img.clipped_columns;
    img.max_excess = std::max(img.max_excess, c.excess);
    column[static_cast<std::size_t>(i)] = c.rgb8;
  }
  for (int y = 0; y < options.height_px; ++y)
    for (int i = 0; i < w; ++i)
      for (int ch = 0; ch < 3; ++ch)
        img.rgb.at(i, y, ch) = column[static_cast<std::size_t>(i)][static_cast<std::size_t>(ch)];
  return img;
}

SideBySide render_side_by_side(const Slab& target, const Slab& replica,
                               const color::BandColorimeter& colorimeter, const EdgeOptions& options,
                               int gap_px) {
  require(gap_px >= 0 && gap_px <= 4096, "gap_px", gap_px, "must be in [0, 4096]");
  SideBySide out;
  out.gap_px = gap_px;
  out.target = render_shadow_edge(target, colorimeter, options);
  out.replica = render_shadow_edge(replica, colorimeter, options);
  const int w = options.width_px, h = options.height_px;
  out.rgb = Image8(2 * w + gap_px, h, 3, 128);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        out.rgb.at(x, y, ch) = out.target.rgb.at(x, y, ch);
        out.rgb.at(w + gap_px + x, y, ch) = out.replica.rgb.at(x, y, ch);
      }
  return out;
}

void write_png(const std::string& path, const Image8& rgb) {
  ImageF f(rgb.width, rgb.height, rgb.channels);
  for (std::size_t i = 0; i < rgb.data.size(); ++i) f.data[i] = static_cast<float>(rgb.data[i]) / 255.0f;
  appfab::write_png(path, f, 8);
}

}  // namespace appfab::editor
