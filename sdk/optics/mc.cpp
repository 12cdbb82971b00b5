// Monte Carlo transport (mc.h). The photon loop follows Wang, Jacques & Zheng 1995 (MCML) §3–4:
// step sizes s = -ln(xi)/mu_t carried across interfaces in optical units, implicit capture
// (deposit (1 - albedo) w at each interaction), Henyey-Greenstein deflection (MCML eq. 3.22, 3.23 for
// the direction update), Fresnel reflection or refraction chosen at random with probability R
// ("all-or-none", MCML §3.7), and Russian roulette below w = 1e-4 with survival chance 1/10 (MCML §3.9).
#include "appfab/optics/mc.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <thread>

#include "appfab/core/blocks.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/rng.h"

namespace appfab::optics {
namespace {

constexpr std::uint64_t kChunkPhotons = 16384;
constexpr double kRouletteThreshold = 1e-4;  // MCML §3.9
constexpr double kRouletteSurvival = 0.1;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Unpolarised Fresnel reflectance and refracted cosine, no argument checks (hot loop).
inline double fresnel_fast(double n1, double n2, double ci, double& ct) {
  if (n1 == n2) {
    ct = ci;
    return 0.0;
  }
  const double k = n1 / n2;
  const double s2 = k * k * (1 - ci * ci);
  if (s2 >= 1) {
    ct = 0;
    return 1.0;
  }
  ct = std::sqrt(1 - s2);
  if (ci > 1 - 1e-12) {
    const double r = (n1 - n2) / (n1 + n2);
    return r * r;
  }
  const double rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct);
  const double rp = (n2 * ci - n1 * ct) / (n2 * ci + n1 * ct);
  return 0.5 * (rs * rs + rp * rp);
}

struct LayerC {
  double albedo, mu_t, inv_mu_t, g, eta, z_top, z_bot, eta_up, eta_down;
  bool clear;
};

struct Tally {
  double R = 0, R2 = 0, T = 0, T2 = 0, A = 0, Ru = 0, Tu = 0;
  std::vector<double> A_layer, Rb, Rb2, Tb, Tb2;
  Tally(std::size_t layers, std::size_t bins)
      : A_layer(layers, 0.0), Rb(bins, 0.0), Rb2(bins, 0.0), Tb(bins, 0.0), Tb2(bins, 0.0) {}
  // The bit-exact bytes of the tally (core/blocks.h) and back.
  std::string pack() const {
    std::vector<double> v = {R, R2, T, T2, A, Ru, Tu};
    for (const auto* part : {&A_layer, &Rb, &Rb2, &Tb, &Tb2}) v.insert(v.end(), part->begin(), part->end());
    return pack_doubles(v);
  }
  static Tally unpack(const std::string& bytes, std::size_t layers, std::size_t bins) {
    const std::vector<double> v = unpack_doubles(bytes);
    Tally t(layers, bins);
    if (v.size() != 7 + layers + 4 * bins)
      throw Error(ErrorCode::kInternal, "optics mc: a chunk tally has " + std::to_string(v.size()) +
                                            " values, not " + std::to_string(7 + layers + 4 * bins));
    t.R = v[0], t.R2 = v[1], t.T = v[2], t.T2 = v[3], t.A = v[4], t.Ru = v[5], t.Tu = v[6];
    auto at = v.begin() + 7;
    for (auto* part : {&t.A_layer, &t.Rb, &t.Rb2, &t.Tb, &t.Tb2}) {
      std::copy(at, at + std::ptrdiff_t(part->size()), part->begin());
      at += std::ptrdiff_t(part->size());
    }
    return t;
  }
  void add(const Tally& o) {
    R += o.R, R2 += o.R2, T += o.T, T2 += o.T2, A += o.A, Ru += o.Ru, Tu += o.Tu;
    for (std::size_t i = 0; i < A_layer.size(); ++i) A_layer[i] += o.A_layer[i];
    for (std::size_t i = 0; i < Rb.size(); ++i) {
      Rb[i] += o.Rb[i], Rb2[i] += o.Rb2[i], Tb[i] += o.Tb[i], Tb2[i] += o.Tb2[i];
    }
  }
};

struct Launch {
  double weight, ux, uz;  // entering weight and refracted direction (uy = 0)
  double specular;
};

class Tracer {
 public:
  Tracer(const McSlab& slab, const McSource& source, const McOptions& options) : source_(source) {
    double z = 0;
    const std::size_t n = slab.layers.size();
    for (std::size_t i = 0; i < n; ++i) {
      const McLayer& l = slab.layers[i];
      LayerC c;
      c.albedo = l.albedo;
      c.mu_t = l.sigma_t_per_mm;
      c.clear = l.sigma_t_per_mm == 0;
      c.inv_mu_t = c.clear ? kInf : 1 / l.sigma_t_per_mm;
      c.g = l.g;
      c.eta = l.eta;
      c.z_top = z;
      z += l.thickness_mm;
      c.z_bot = z;
      c.eta_up = i == 0 ? slab.eta_above : slab.layers[i - 1].eta;
      c.eta_down = i + 1 == n ? slab.eta_below : slab.layers[i + 1].eta;
      layers_.push_back(c);
    }
    inv_dr_ = options.r_bins / options.r_max_mm;
    bins_ = options.r_bins;
    const double ci = std::cos(source.incidence_deg * std::numbers::pi / 180);
    double ct;
    if (source.kind == McSource::kInside) {
      launch_ = {1.0, std::sqrt(std::max(0.0, 1 - ci * ci)), ci, 0.0};
      if (slab.eta_above != slab.layers[0].eta) {
        // Refracted direction of the incidence angle, as a pencil beam would have it after entry.
        const double c = refracted_cos(slab.eta_above, slab.layers[0].eta, ci);
        launch_ = {1.0, std::sqrt(std::max(0.0, 1 - c * c)), c, 0.0};
      }
    } else {
      const double R = fresnel_fast(slab.eta_above, slab.layers[0].eta, ci, ct);
      launch_ = {1 - R, std::sqrt(std::max(0.0, 1 - ct * ct)), ct, R};
    }
  }

  double specular() const { return launch_.specular; }

  void run_chunk(std::uint64_t seed, std::uint64_t chunk, std::uint64_t count, Tally& t) const {
    Rng rng(seed, chunk);
    for (std::uint64_t p = 0; p < count; ++p) trace(rng, t);
  }

 private:
  void scatter(double g, double& ux, double& uy, double& uz, Rng& rng) const {
    double ct;
    if (g == 0) {
      ct = 2 * rng.uniform() - 1;
    } else {  // HG inversion, MCML eq. 3.28
      const double t = (1 - g * g) / (1 - g + 2 * g * rng.uniform());
      ct = std::clamp((1 + g * g - t * t) / (2 * g), -1.0, 1.0);
    }
    const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
    double cp, sp;
    unit_azimuth(rng, cp, sp);  // rng.h
    if (g == 0) {               // isotropic: the new direction does not depend on the old one
      ux = st * cp;
      uy = st * sp;
      uz = ct;
      return;
    }
    if (std::fabs(uz) > 0.99999) {
      ux = st * cp;
      uy = st * sp;
      uz = uz > 0 ? ct : -ct;
      return;
    }
    const double tmp = std::sqrt(1 - uz * uz);  // MCML eq. 3.24
    const double nux = st * (ux * uz * cp - uy * sp) / tmp + ux * ct;
    const double nuy = st * (uy * uz * cp + ux * sp) / tmp + uy * ct;
    const double nuz = -st * cp * tmp + uz * ct;
    ux = nux, uy = nuy, uz = nuz;
  }

  void trace(Rng& rng, Tally& t) const {
    double x = 0, y = 0, z = 0;
    if (source_.kind == McSource::kDisk) {
      const double r = source_.disk_radius_mm * std::sqrt(rng.uniform());
      const double phi = 2 * std::numbers::pi * rng.uniform();
      x = r * std::cos(phi);
      y = r * std::sin(phi);
    }
    double ux = launch_.ux, uy = 0, uz = launch_.uz, w = launch_.weight;
    std::size_t li = 0;
    const std::size_t last = layers_.size() - 1;
    bool scattered = false;
    double s_left = 0;  // optical depth left of the current step
    for (;;) {
      if (s_left <= 0) s_left = -std::log(rng.uniform());
      const LayerC& L = layers_[li];
      const double db = uz > 0 ? (L.z_bot - z) / uz : uz < 0 ? (L.z_top - z) / uz : kInf;
      const double s = s_left * L.inv_mu_t;
      if (s < db) {  // interaction inside the layer
        x += s * ux, y += s * uy, z += s * uz;
        s_left = 0;
        const double dw = w * (1 - L.albedo);
        t.A += dw;
        t.A_layer[li] += dw;
        w -= dw;
        scatter(L.g, ux, uy, uz, rng);
        scattered = true;
        if (w < kRouletteThreshold) {
          if (rng.uniform() < kRouletteSurvival) {
            w /= kRouletteSurvival;
          } else {
            return;
          }
        }
        continue;
      }
      if (!std::isfinite(db)) return;  // horizontal flight in a clear layer: never comes back
      x += db * ux, y += db * uy;
      const bool up = uz < 0;
      z = up ? L.z_top : L.z_bot;
      if (!L.clear) s_left -= db * L.mu_t;
      const double n2 = up ? L.eta_up : L.eta_down;
      double ct;
      const double R = fresnel_fast(L.eta, n2, std::fabs(uz), ct);
      if (R > 0 && rng.uniform() < R) {
        uz = -uz;  // internal reflection
        continue;
      }
      if (up && li == 0) {
        tally(t, x, y, w, true, scattered);
        return;
      }
      if (!up && li == last) {
        tally(t, x, y, w, false, scattered);
        return;
      }
      const double k = L.eta / n2;  // Snell
      ux *= k, uy *= k;
      uz = up ? -ct : ct;
      li = up ? li - 1 : li + 1;
    }
  }

  void tally(Tally& t, double x, double y, double w, bool top, bool scattered) const {
    const double r = std::sqrt(x * x + y * y);
    const double fb = r * inv_dr_;
    const bool in_range = fb < double(bins_);
    const std::size_t b = in_range ? std::size_t(fb) : 0;
    if (top) {
      t.R += w, t.R2 += w * w;
      if (!scattered) t.Ru += w;
      if (in_range) t.Rb[b] += w, t.Rb2[b] += w * w;
    } else {
      t.T += w, t.T2 += w * w;
      if (!scattered) t.Tu += w;
      if (in_range) t.Tb[b] += w, t.Tb2[b] += w * w;
    }
  }

  McSource source_;
  std::vector<LayerC> layers_;
  Launch launch_;
  double inv_dr_;
  int bins_;
};

}  // namespace

void McSlab::validate() const {
  require(!layers.empty(), "McSlab.layers: at least one layer is needed");
  require(std::isfinite(eta_above) && eta_above > 0, "McSlab.eta_above", eta_above, "must be > 0");
  require(std::isfinite(eta_below) && eta_below > 0, "McSlab.eta_below", eta_below, "must be > 0");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const McLayer& l = layers[i];
    const std::string p = "McSlab.layers[" + std::to_string(i) + "].";
    require(l.albedo >= 0 && l.albedo <= 1, p + "albedo", l.albedo, "must be in [0, 1]");
    require(std::isfinite(l.sigma_t_per_mm) && l.sigma_t_per_mm >= 0, p + "sigma_t_per_mm", l.sigma_t_per_mm,
            "must be finite and >= 0");
    require(l.g > -1 && l.g < 1, p + "g", l.g, "must be in (-1, 1)");
    require(std::isfinite(l.eta) && l.eta > 0, p + "eta", l.eta, "must be > 0");
    const bool last = i + 1 == layers.size();
    require(l.thickness_mm > 0 && (std::isfinite(l.thickness_mm) || last), p + "thickness_mm", l.thickness_mm,
            "must be > 0 (+inf only for the last layer)");
    require(std::isfinite(l.thickness_mm) || l.sigma_t_per_mm > 0, p + "sigma_t_per_mm", l.sigma_t_per_mm,
            "a semi-infinite layer must scatter or absorb (> 0)");
  }
}

void McSource::validate() const {
  require(kind == kPencil || kind == kDisk || kind == kInside, "McSource.kind", double(kind), "unknown kind");
  require(incidence_deg >= 0 && incidence_deg < 90, "McSource.incidence_deg", incidence_deg,
          "must be in [0, 90)");
  require(kind != kDisk || (std::isfinite(disk_radius_mm) && disk_radius_mm > 0), "McSource.disk_radius_mm",
          disk_radius_mm, "must be > 0");
}

void McOptions::validate() const {
  // The count as given (as a double, 10000000001 would print as 1e+10).
  require(photons >= 1 && photons <= kMaxMcPhotons,
          "McOptions.photons = " + std::to_string(photons) +
              ": must be in [1, 1e10] (kMaxMcPhotons: longer runs are refused)");
  require(threads >= 0 && threads <= 1024, "McOptions.threads", threads, "must be in [0, 1024] (0 = all)");
  require(std::isfinite(r_max_mm) && r_max_mm > 0, "McOptions.r_max_mm", r_max_mm, "must be > 0");
  require(r_bins >= 1 && r_bins <= 100000, "McOptions.r_bins", r_bins, "must be in [1, 100000]");
}

McResult run_mc(const McSlab& slab, const McSource& source, const McOptions& options) {
  slab.validate();
  source.validate();
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  const Tracer tracer(slab, source, options);
  const std::size_t bins = std::size_t(options.r_bins), nl = slab.layers.size();
  int threads =
      options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const std::uint64_t chunks = (options.photons + kChunkPhotons - 1) / kChunkPhotons;
  threads = int(std::min<std::uint64_t>(std::uint64_t(threads), chunks));

  // Chunks are handed to the executor in waves (8 per thread and process) and their tallies come back
  // in chunk order, so the sums below are the same whoever traced each chunk (core/blocks.h).
  const BlockExecutor& executor = options.executor ? *options.executor : local_executor();
  const std::uint64_t wave = std::uint64_t(threads) * 8 * std::uint64_t(std::max(1, executor.ranks()));
  Tally total(nl, bins);
  Progress progress("optics mc: photons", options.photons);
  auto chunk_photons = [&](std::uint64_t c) {
    return std::min(kChunkPhotons, options.photons - c * kChunkPhotons);
  };
  for (std::uint64_t w0 = 0; w0 < chunks; w0 += wave) {
    const std::uint64_t w1 = std::min(chunks, w0 + wave);
    const std::vector<std::string> tallies = executor.run(
        std::size_t(w1 - w0), threads,
        [&](std::size_t k) {
          Tally t(nl, bins);
          tracer.run_chunk(options.seed, w0 + k, chunk_photons(w0 + k), t);
          return t.pack();
        },
        &progress, [&](std::size_t k) { return chunk_photons(w0 + k); });
    for (const std::string& t : tallies) total.add(Tally::unpack(t, nl, bins));  // chunk order
  }
  progress.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const double n = double(options.photons);
  McResult r;
  r.photons = options.photons;
  r.threads_used = threads;
  r.specular_reflectance = tracer.specular();
  r.diffuse_reflectance = total.R / n;
  r.diffuse_reflectance_stderr = mean_stderr(total.R, total.R2, n);
  r.transmittance = total.T / n;
  r.transmittance_stderr = mean_stderr(total.T, total.T2, n);
  r.absorbed = total.A / n;
  r.unscattered_reflectance = total.Ru / n;
  r.unscattered_transmittance = total.Tu / n;
  for (double a : total.A_layer) r.absorbed_per_layer.push_back(a / n);
  const double dr = options.r_max_mm / options.r_bins;
  for (std::size_t b = 0; b < bins; ++b) {
    const double area = std::numbers::pi * dr * dr * double(2 * b + 1);
    r.r_mm.push_back((double(b) + 0.5) * dr);
    r.R_per_mm2.push_back(total.Rb[b] / n / area);
    r.R_stderr.push_back(mean_stderr(total.Rb[b], total.Rb2[b], n) / area);
    r.T_per_mm2.push_back(total.Tb[b] / n / area);
    r.T_stderr.push_back(mean_stderr(total.Tb[b], total.Tb2[b], n) / area);
  }
  r.photons_per_second = seconds > 0 ? n / seconds : 0;
  return r;
}

}  // namespace appfab::optics
