// Volumetric path tracing with the diffusion switch (vpt.h); spec §5.1, §5.3–5.4.
#include "appfab/granular/vpt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"
#include "appfab/granular/diffusion.h"
#include "appfab/optics/rng.h"
#include "vec.h"

namespace appfab::granular {

void Medium::validate() const {
  require(std::isfinite(sigma_t_per_mm) && sigma_t_per_mm > 0, "medium.sigma_t_per_mm", sigma_t_per_mm,
          "must be finite and > 0");
  require(albedo >= 0 && albedo <= 1, "medium.albedo", albedo, "must be in [0, 1]");
}

void Beam::validate() const {
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(origin_mm[i]), "beam.origin_mm[" + std::to_string(i) + "]", origin_mm[i],
            "must be finite");
  }
  const double n2 = direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2];
  require(std::fabs(n2 - 1) < 1e-9, "beam.direction", std::sqrt(n2), "must be a unit vector");
}

void VptOptions::validate() const {
  require(photons >= 1 && photons <= kMaxVptPhotons,
          "vpt.photons = " + std::to_string(photons) + ": must be in [1, 1e10] (longer runs are refused)");
  require(threads >= 0 && threads <= 1024, "vpt.threads", threads, "must be in [0, 1024] (0 = all)");
  require(std::isfinite(r_max_mm) && r_max_mm > 0, "vpt.r_max_mm", r_max_mm, "must be finite and > 0");
  require(r_bins >= 1 && r_bins <= 100000, "vpt.r_bins", r_bins, "must be in [1, 100000]");
  require(low_order_events >= 0, "vpt.low_order_events", low_order_events, "must be >= 0");
  require(std::isfinite(diffusion.distance_scale) && diffusion.distance_scale >= 0.25,
          "vpt.diffusion.distance_scale", diffusion.distance_scale, "must be finite and >= 0.25");
}

using namespace detail;

namespace {

constexpr double kRouletteThreshold = 1e-4;  // as optics/mc.cpp (MCML §3.9)
constexpr double kRouletteSurvival = 0.1;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- boundaries (shape.h) as the tracer sees them ----
struct SlabGeom {
  double d;
  // The distance to the boundary along u (infinity when there is none): the hot loop's query.
  double exit_t(const Vec3& p, const Vec3& u, int) const {
    if (u[2] > 0) return std::isfinite(d) ? std::max(0.0, (d - p[2]) / u[2]) : kInf;
    if (u[2] < 0) return std::max(0.0, -p[2] / u[2]);
    return kInf;
  }
  bool exit(const Vec3& p, const Vec3& u, int face, Hit& h) const {
    h.t_mm = exit_t(p, u, face);
    if (!std::isfinite(h.t_mm)) return false;
    h.normal = {0, 0, u[2] > 0 ? 1.0 : -1.0};
    h.point = add(p, u, h.t_mm);
    h.point[2] = u[2] > 0 ? d : 0;
    h.face = -1;
    return true;
  }
  bool enter(const Vec3& p, const Vec3& u, int, Hit& h) const {
    if (p[2] < 0 && u[2] > 0) {
      h.t_mm = -p[2] / u[2];
      h.point = add(p, u, h.t_mm);
      h.point[2] = 0;
      h.normal = {0, 0, -1};
    } else if (p[2] > d && u[2] < 0) {
      h.t_mm = (d - p[2]) / u[2];
      h.point = add(p, u, h.t_mm);
      h.point[2] = d;
      h.normal = {0, 0, 1};
    } else {
      return false;
    }
    h.face = -1;
    return true;
  }
  void nearest(const Vec3& p, Hit& h) const {
    const bool top = p[2] <= d - p[2];
    h.t_mm = std::fabs(top ? p[2] : d - p[2]);
    h.point = {p[0], p[1], top ? 0.0 : d};
    h.normal = {0, 0, top ? -1.0 : 1.0};
    h.face = -1;
  }
  Vec3 outward(const Hit& h) const { return h.normal; }
  static constexpr bool kConvex = true;
};

struct SphereGeom {
  double R;
  Vec3 c;
  double exit_t(const Vec3& p, const Vec3& u, int) const {
    const Vec3 o{p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const double b = dot(o, u), cc = dot(o, o) - R * R;
    return std::max(0.0, -b + std::sqrt(std::max(0.0, b * b - cc)));
  }
  bool exit(const Vec3& p, const Vec3& u, int, Hit& h) const {
    const Vec3 o{p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const double b = dot(o, u), cc = dot(o, o) - R * R;
    h.t_mm = std::max(0.0, -b + std::sqrt(std::max(0.0, b * b - cc)));
    finish(p, u, h);
    return true;
  }
  bool enter(const Vec3& p, const Vec3& u, int, Hit& h) const {
    const Vec3 o{p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const double b = dot(o, u), cc = dot(o, o) - R * R, disc = b * b - cc;
    if (disc < 0 || cc <= 0) return false;
    const double t = -b - std::sqrt(disc);
    if (t <= 1e-12 * R) return false;
    h.t_mm = t;
    finish(p, u, h);
    return true;
  }
  void finish(const Vec3& p, const Vec3& u, Hit& h) const {
    const Vec3 q = add(p, u, h.t_mm);
    Vec3 n{q[0] - c[0], q[1] - c[1], q[2] - c[2]};
    const double l = std::sqrt(dot(n, n));
    for (double& x : n) x /= l;
    h.normal = n;
    h.point = add(c, n, R);
    h.face = -1;
  }
  void nearest(const Vec3& p, Hit& h) const {
    Vec3 n{p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const double l = std::sqrt(dot(n, n));
    if (l > 0) {
      for (double& x : n) x /= l;
    } else {
      n = {0, 0, 1};
    }
    h.normal = n;
    h.point = add(c, n, R);
    h.t_mm = std::fabs(R - l);
    h.face = -1;
  }
  Vec3 outward(const Hit& h) const { return h.normal; }
  static constexpr bool kConvex = true;
};

struct MeshGeom {
  const MeshShape* m;
  double exit_t(const Vec3& p, const Vec3& u, int skip) const {
    Hit h;
    return m->exit(p, u, skip, h) ? h.t_mm : kInf;
  }
  bool exit(const Vec3& p, const Vec3& u, int skip, Hit& h) const { return m->exit(p, u, skip, h); }
  bool enter(const Vec3& p, const Vec3& u, int skip, Hit& h) const { return m->enter(p, u, skip, h); }
  void nearest(const Vec3& p, Hit& h) const { m->nearest(p, h); }
  Vec3 outward(const Hit& h) const { return m->face_normal(h.face); }
  static constexpr bool kConvex = false;
};

struct Tally {
  double R = 0, R2 = 0, T = 0, T2 = 0, A = 0, Rh = 0, Rh2 = 0;
  std::uint64_t events = 0, da = 0;
  std::vector<double> Rb, Rb2;
  explicit Tally(std::size_t bins) : Rb(bins, 0.0), Rb2(bins, 0.0) {}
  void clear() {
    R = R2 = T = T2 = A = Rh = Rh2 = 0;
    events = da = 0;
    std::fill(Rb.begin(), Rb.end(), 0.0);
    std::fill(Rb2.begin(), Rb2.end(), 0.0);
  }
  void add(const Tally& o) {
    R += o.R, R2 += o.R2, T += o.T, T2 += o.T2, A += o.A, Rh += o.Rh, Rh2 += o.Rh2;
    events += o.events, da += o.da;
    for (std::size_t i = 0; i < Rb.size(); ++i) Rb[i] += o.Rb[i], Rb2[i] += o.Rb2[i];
  }
};

template <typename Geom>
class Tracer {
 public:
  Tracer(const Geom& geom, const Medium& medium, const Hit& entry, const Vec3& direction, const VptOptions& o)
      : geom_(geom),
        medium_(medium),
        entry_(entry),
        dir0_(direction),
        inv_sigma_t_(1 / medium.sigma_t_per_mm),
        isotropic_(medium.phase.kind() == PhaseFunction::Kind::kHenyeyGreenstein &&
                   medium.phase.mean_cosine() == 0),
        inv_dr_(o.r_bins / o.r_max_mm),
        bins_(o.r_bins),
        low_order_(o.low_order_events),
        da_(o.diffusion.enabled),
        shift_source_(o.diffusion.shift_source),
        params_(DiffusionParams::from(medium.sigma_t_per_mm, medium.albedo, medium.phase.mean_cosine())) {
    d_switch_ = o.diffusion.distance_scale * params_.d_da_mm;
    hg_ = medium.phase.kind() == PhaseFunction::Kind::kHenyeyGreenstein;
    g_ = medium.phase.mean_cosine();
    const double g = medium.phase.mean_cosine();
    shift_mm_ = g > 0 ? g / (medium.sigma_t_per_mm * (1 - g)) : 0.0;
  }

  double d_switch() const { return da_ ? d_switch_ : 0.0; }

  void run_block(std::uint64_t seed, std::uint64_t block, std::uint64_t count, Tally& t) const {
    optics::Rng rng(seed, block);
    for (std::uint64_t p = 0; p < count; ++p) trace(rng, t);
  }

 private:
  void scatter(Vec3& u, optics::Rng& rng) const {
    if (isotropic_) {
      const double ct = 2 * rng.uniform() - 1, st = std::sqrt(std::max(0.0, 1 - ct * ct));
      double cp, sp;
      optics::unit_azimuth(rng, cp, sp);
      u = {st * cp, st * sp, ct};
      return;
    }
    double ct;
    if (hg_) {  // HG inversion inline (MCML eq. 3.28; phase.cpp's sampler is out of line)
      const double tt = (1 - g_ * g_) / (1 - g_ + 2 * g_ * rng.uniform());
      ct = std::clamp((1 + g_ * g_ - tt * tt) / (2 * g_), -1.0, 1.0);
    } else {
      ct = medium_.phase.sample_cos(rng.uniform());
    }
    u = around(u, ct, rng);
  }

  // The path has reached the boundary at h leaving along u: it re-enters a non-convex mesh (true, the
  // state moved there) or escapes and is tallied (false).
  bool leave(const Hit& h, const Vec3& out_normal, Vec3& p, const Vec3& u, int& face, double w, bool high,
             Tally& t) const {
    if constexpr (!Geom::kConvex) {
      Hit again;
      // A real re-entry crosses a gap; a hit within 10 ray offsets is the exit's own surface
      // (an edge shared by two faces), which would make the path bounce in place.
      if (geom_.enter(h.point, u, h.face, again) && again.t_mm > 10 * geom_.m->tolerance_mm()) {
        p = again.point;
        face = again.face;
        return true;
      }
    }
    if (dot(out_normal, entry_normal_()) > 0) {
      t.R += w, t.R2 += w * w;
      if (high) t.Rh += w, t.Rh2 += w * w;
      const Vec3 dr{h.point[0] - entry_.point[0], h.point[1] - entry_.point[1], h.point[2] - entry_.point[2]};
      const double fb = std::sqrt(dot(dr, dr)) * inv_dr_;
      if (fb < double(bins_)) {
        const std::size_t b = std::size_t(fb);
        t.Rb[b] += w, t.Rb2[b] += w * w;
      }
    } else {
      t.T += w, t.T2 += w * w;
    }
    (void)p;
    return false;
  }
  const Vec3& entry_normal_() const { return entry_.normal; }

  // The diffusion connection at vertex p (incoming direction u, weight w after the vertex's absorption):
  // false when the path ended (escaped, tallied); true when it re-entered the mesh (p, u, face updated).
  bool diffuse(Vec3& p, Vec3& u, int& face, double& w, const Hit& near_hit, optics::Rng& rng,
               Tally& t) const {
    ++t.da;
    Vec3 src = p;
    Hit nb = near_hit;
    if (shift_source_ && shift_mm_ > 0) {
      Hit ex;
      const bool crosses = geom_.exit(p, u, -1, ex) && ex.t_mm <= shift_mm_;
      if (!crosses) {
        const Vec3 moved = add(p, u, shift_mm_);
        Hit nm;
        geom_.nearest(moved, nm);
        if (nm.t_mm > 0) src = moved, nb = nm;
      }
    }
    const Vec3 n = nb.normal;  // outward at the near boundary point
    const double z_r = std::max(nb.t_mm, 1e-12);
    Hit aux;
    const Vec3 down{-n[0], -n[1], -n[2]};
    double thickness = kInf;
    const bool far = geom_.exit(src, down, -1, aux);
    Vec3 far_normal{};
    if (far) {
      far_normal = geom_.outward(aux);
      const Vec3 a{aux.point[0] - src[0], aux.point[1] - src[1], aux.point[2] - src[2]};
      thickness = z_r + std::max(std::fabs(dot(a, far_normal)), 1e-9 * z_r);  // §5.4: d = z_r + z_a
    }
    const Multipole mp(params_, z_r, thickness);
    const double u_side = rng.uniform(), u_image = rng.uniform(), u_rho = rng.uniform();
    const DaSample s = mp.sample(u_side, u_image, u_rho);
    const double w_in = w;
    w *= s.weight;
    t.A += std::max(0.0, w_in - w);
    const Vec3& base = s.top ? nb.point : aux.point;
    const Vec3& plane_n = s.top ? n : far_normal;
    Vec3 t1, t2;
    basis(plane_n, t1, t2);
    double cp, sp;
    optics::unit_azimuth(rng, cp, sp);
    const Vec3 q{base[0] + s.rho_mm * (cp * t1[0] + sp * t2[0]),
                 base[1] + s.rho_mm * (cp * t1[1] + sp * t2[1]),
                 base[2] + s.rho_mm * (cp * t1[2] + sp * t2[2])};
    Hit exit_hit;
    geom_.nearest(q, exit_hit);
    const Vec3 out_n = geom_.outward(exit_hit);
    // The exitance leaves cosine-distributed about the outward normal (VPT resumes at the exit point).
    u = around(out_n, std::sqrt(rng.uniform()), rng);
    p = exit_hit.point;
    face = exit_hit.face;
    return leave(exit_hit, out_n, p, u, face, w, true, t);
  }

  void trace(optics::Rng& rng, Tally& t) const {
    Vec3 p = entry_.point, u = dir0_;
    int face = entry_.face;
    double w = 1;
    std::uint64_t events = 0;
    const double albedo = medium_.albedo;
    for (;;) {
      const double s = -std::log(rng.uniform()) * inv_sigma_t_;
      Hit h;
      if constexpr (Geom::kConvex) {  // the distance alone; the exit point only when the path leaves
        if (s >= geom_.exit_t(p, u, face)) {
          geom_.exit(p, u, face, h);
          leave(h, geom_.outward(h), p, u, face, w, int(events) > low_order_, t);
          break;
        }
      } else if (geom_.exit(p, u, face, h) && s >= h.t_mm) {
        if (leave(h, geom_.outward(h), p, u, face, w, int(events) > low_order_, t)) continue;
        break;
      }
      p = add(p, u, s);
      face = -1;
      ++events;
      const double dw = w * (1 - albedo);
      t.A += dw;
      w -= dw;
      if (da_) {
        Hit nb;
        geom_.nearest(p, nb);
        if (nb.t_mm > d_switch_) {
          if (diffuse(p, u, face, w, nb, rng, t)) continue;
          break;
        }
      }
      scatter(u, rng);
      if (w < kRouletteThreshold) {
        if (rng.uniform() < kRouletteSurvival) {
          w /= kRouletteSurvival;
        } else {
          break;
        }
      }
    }
    t.events += events;
  }

  Geom geom_;
  const Medium& medium_;
  Hit entry_;
  Vec3 dir0_;
  double inv_sigma_t_;
  bool isotropic_;
  double inv_dr_;
  int bins_, low_order_;
  bool da_, shift_source_;
  DiffusionParams params_;
  double d_switch_ = 0, shift_mm_ = 0;
  bool hg_ = false;
  double g_ = 0;
};

template <typename Geom>
VptResult run(const Geom& geom, const Medium& medium, const Beam& beam, const VptOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  Hit entry;
  require(geom.enter(beam.origin_mm, beam.direction, -1, entry),
          "beam: misses the medium (origin_mm must be outside it, pointing at it)");
  entry.normal = geom.outward(entry);
  const Tracer<Geom> tracer(geom, medium, entry, beam.direction, o);
  const std::size_t bins = std::size_t(o.r_bins);
  int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const std::uint64_t blocks = (o.photons + kVptBlockPhotons - 1) / kVptBlockPhotons;
  threads = int(std::min<std::uint64_t>(std::uint64_t(threads), blocks));
  const std::uint64_t wave = std::uint64_t(threads) * 8;
  Tally total(bins);
  std::vector<Tally> wave_tallies(std::size_t(std::min(wave, blocks)), Tally(bins));
  Progress progress("granular vpt: photons", o.photons);
  for (std::uint64_t w0 = 0; w0 < blocks; w0 += wave) {
    const std::uint64_t w1 = std::min(blocks, w0 + wave);
    parallel_for(std::size_t(w1 - w0), threads, [&](std::size_t i) {
      const std::uint64_t b = w0 + i;
      Tally& t = wave_tallies[i];
      t.clear();
      const std::uint64_t count = std::min(kVptBlockPhotons, o.photons - b * kVptBlockPhotons);
      tracer.run_block(o.seed, b, count, t);
      progress.advance(count);
    });
    for (std::uint64_t b = w0; b < w1; ++b) total.add(wave_tallies[std::size_t(b - w0)]);  // block order
  }
  progress.finish();
  const double n = double(o.photons);
  VptResult r;
  r.photons = o.photons;
  r.threads_used = threads;
  r.reflectance = total.R / n;
  r.reflectance_stderr = optics::mean_stderr(total.R, total.R2, n);
  r.transmittance = total.T / n;
  r.transmittance_stderr = optics::mean_stderr(total.T, total.T2, n);
  r.absorbed = total.A / n;
  r.high_order_reflectance = total.Rh / n;
  r.high_order_reflectance_stderr = optics::mean_stderr(total.Rh, total.Rh2, n);
  r.events = total.events;
  r.da_evaluations = total.da;
  r.events_per_photon = double(total.events) / n;
  r.da_per_photon = double(total.da) / n;
  r.d_da_mm = tracer.d_switch();
  const double dr = o.r_max_mm / o.r_bins;
  for (std::size_t b = 0; b < bins; ++b) {
    const double area = std::numbers::pi * dr * dr * double(2 * b + 1);
    r.r_mm.push_back((double(b) + 0.5) * dr);
    r.R_per_mm2.push_back(total.Rb[b] / n / area);
    r.R_stderr.push_back(optics::mean_stderr(total.Rb[b], total.Rb2[b], n) / area);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

VptResult run_vpt(const Shape& shape, const Medium& medium, const Beam& beam, const VptOptions& options) {
  medium.validate();
  beam.validate();
  options.validate();
  if (const auto* slab = std::get_if<SlabShape>(&shape)) {
    slab->validate();
    return run(SlabGeom{slab->thickness_mm}, medium, beam, options);
  }
  if (const auto* sphere = std::get_if<SphereShape>(&shape)) {
    sphere->validate();
    return run(SphereGeom{sphere->radius_mm, {0, 0, sphere->radius_mm}}, medium, beam, options);
  }
  return run(MeshGeom{&std::get<MeshShape>(shape)}, medium, beam, options);
}

}  // namespace appfab::granular
