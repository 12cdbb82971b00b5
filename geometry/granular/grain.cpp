// Grain statistics by ray tracing one dielectric grain (grain.h); spec §5.1–5.2 (Meng et al. 2015's
// per-grain precomputation), the medium of a packing, and the §5.2 diffusion parameters.
#include "appfab/granular/grain.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/rng.h"
#include "vec.h"

namespace appfab::granular {

using namespace detail;

void GrainOptions::validate() const {
  require(std::isfinite(ior) && ior > 1 && ior <= 4, "grain.ior", ior, "must be in (1, 4]");
  require(std::isfinite(absorption_per_mm) && absorption_per_mm >= 0, "grain.absorption_per_mm",
          absorption_per_mm, "must be finite and >= 0 (negative absorption)");
  require(std::isfinite(radius_mm) && radius_mm > 0, "grain.radius_mm", radius_mm, "must be finite and > 0");
  require(rays >= 1000 && rays <= 1000000000ULL,
          "grain.rays = " + std::to_string(rays) + ": must be in [1000, 1e9]");
  require(bins >= 8 && bins <= 100000, "grain.bins", bins, "must be in [8, 100000]");
  require(threads >= 0 && threads <= 1024, "grain.threads", threads, "must be in [0, 1024] (0 = all)");
}

namespace {

constexpr std::uint64_t kBlockRays = 65536;
constexpr int kMaxInterfaces = 1000;  // a ray still inside after this many interfaces is absorbed (weight ~0)

struct SphereGrain {  // unit sphere at the origin
  bool enter(const Vec3& p, const Vec3& d, Hit& h) const {
    const double b = dot(p, d), cc = dot(p, p) - 1, disc = b * b - cc;
    if (disc <= 0) return false;
    h.t_mm = -b - std::sqrt(disc);
    if (h.t_mm <= 0) return false;
    h.point = add(p, d, h.t_mm);
    h.normal = h.point;
    h.face = -1;
    return true;
  }
  void exit(const Vec3& p, const Vec3& d, int, Hit& h) const {
    h.t_mm = std::max(0.0, -2 * dot(p, d));  // p on the unit sphere: the chord
    h.point = add(p, d, h.t_mm);
    const double l = std::sqrt(dot(h.point, h.point));
    for (double& x : h.point) x /= l;
    h.normal = h.point;
    h.face = -1;
  }
};

struct MeshGrain {
  const MeshShape* m;
  bool enter(const Vec3& p, const Vec3& d, Hit& h) const {
    if (!m->enter(p, d, -1, h)) return false;
    h.normal = m->face_normal(h.face);
    return true;
  }
  void exit(const Vec3& p, const Vec3& d, int face, Hit& h) const {
    if (!m->exit(p, d, face, h)) {  // numerically outside already: leave where we are
      h.t_mm = 0, h.point = p, h.face = face, h.normal = m->face_normal(face);
      return;
    }
    h.normal = m->face_normal(h.face);
  }
};

struct Tally {
  std::uint64_t hits = 0;
  double absorbed = 0;
  std::vector<double> phase;                  // bins
  std::vector<std::vector<double>> by_order;  // kMaxOrders x bins
  explicit Tally(int bins)
      : phase(std::size_t(bins), 0.0), by_order(kMaxOrders, std::vector<double>(std::size_t(bins), 0.0)) {}
  void add(const Tally& o) {
    hits += o.hits, absorbed += o.absorbed;
    for (std::size_t i = 0; i < phase.size(); ++i) phase[i] += o.phase[i];
    for (int k = 0; k < kMaxOrders; ++k)
      for (std::size_t i = 0; i < phase.size(); ++i)
        by_order[std::size_t(k)][i] += o.by_order[std::size_t(k)][i];
  }
};

// Reflection or refraction at an interface with outward normal n (d: travelling direction).
// Returns true when the ray crossed the interface.
bool interact(Vec3& d, const Vec3& n, bool inside, double ior, optics::Rng& rng) {
  const double dn = dot(d, n);
  const Vec3 nf = dn < 0 ? n : Vec3{-n[0], -n[1], -n[2]};  // facing the ray
  const double cosi = std::min(1.0, std::fabs(dn));
  const double n1 = inside ? ior : 1.0, n2 = inside ? 1.0 : ior;
  const double R = optics::fresnel_reflectance(n1, n2, cosi);
  if (rng.uniform() < R) {
    d = add(d, nf, 2 * cosi);
    return false;
  }
  const double k = n1 / n2, cost = optics::refracted_cos(n1, n2, cosi);
  d = {k * d[0] + (k * cosi - cost) * nf[0], k * d[1] + (k * cosi - cost) * nf[1],
       k * d[2] + (k * cosi - cost) * nf[2]};
  const double l = std::sqrt(dot(d, d));
  for (double& x : d) x /= l;
  return true;
}

template <typename Geom>
void trace_block(const Geom& geom, const Vec3& centre, double r0, double sigma_a_local, double ior, int bins,
                 std::uint64_t seed, std::uint64_t block, std::uint64_t count, Tally& t) {
  optics::Rng rng(seed, block);
  for (std::uint64_t i = 0; i < count; ++i) {
    const Vec3 d0 = around({0, 0, 1}, 2 * rng.uniform() - 1, rng);  // uniform direction
    Vec3 t1, t2;
    basis(d0, t1, t2);
    const double b = r0 * std::sqrt(rng.uniform());
    double cp, sp;
    optics::unit_azimuth(rng, cp, sp);
    Vec3 o = add(centre, d0, -2 * r0);
    o = add(add(o, t1, b * cp), t2, b * sp);
    Hit h;
    if (!geom.enter(o, d0, h)) continue;
    ++t.hits;
    Vec3 d = d0;
    double w = 1;
    int chords = 0;
    bool inside = interact(d, h.normal, false, ior, rng);
    int n = 0;
    while (inside && n++ < kMaxInterfaces) {
      geom.exit(h.point, d, h.face, h);
      ++chords;
      w *= std::exp(-sigma_a_local * h.t_mm);
      inside = !interact(d, h.normal, true, ior, rng);
    }
    if (inside) {  // trapped beyond kMaxInterfaces interfaces
      t.absorbed += w;
      continue;
    }
    t.absorbed += 1 - w;
    const double mu = std::clamp(dot(d, d0), -1.0, 1.0);
    const std::size_t bin = std::min(std::size_t((mu + 1) * 0.5 * bins), std::size_t(bins - 1));
    t.phase[bin] += w;
    t.by_order[std::size_t(std::min(chords, kMaxOrders - 1))][bin] += w;
  }
}

}  // namespace

GrainStats trace_grain(const GrainOptions& o) {
  o.validate();
  const auto start = std::chrono::steady_clock::now();
  std::optional<MeshShape> shape;
  Vec3 centre{0, 0, 0};
  double r0 = 1;
  if (o.mesh) {
    shape = MeshShape::from_solid(*o.mesh, o.mesh_name);
    Vec3 lo = o.mesh->vertices.front(), hi = lo;
    for (const auto& v : o.mesh->vertices)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    for (int k = 0; k < 3; ++k) centre[k] = 0.5 * (lo[k] + hi[k]);
    r0 = 0;
    for (const auto& v : o.mesh->vertices) {
      const Vec3 e{v[0] - centre[0], v[1] - centre[1], v[2] - centre[2]};
      r0 = std::max(r0, std::sqrt(dot(e, e)));
    }
  }
  // Trace in the shape's own units (sphere: radius 1): absorption per local unit = per mm * mm per unit.
  const double sigma_a_local = o.absorption_per_mm * (o.radius_mm / r0);
  const std::uint64_t blocks = (o.rays + kBlockRays - 1) / kBlockRays;
  Tally total(o.bins);
  std::vector<Tally> tallies(std::size_t(blocks), Tally(o.bins));
  Progress progress("granular grain: rays", o.rays);
  int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  parallel_for(std::size_t(blocks), threads, [&](std::size_t b) {
    const std::uint64_t count = std::min(kBlockRays, o.rays - b * kBlockRays);
    if (shape) {
      trace_block(MeshGrain{&*shape}, centre, r0, sigma_a_local, o.ior, o.bins, o.seed, b, count, tallies[b]);
    } else {
      trace_block(SphereGrain{}, centre, r0, sigma_a_local, o.ior, o.bins, o.seed, b, count, tallies[b]);
    }
    progress.advance(count);
  });
  progress.finish();
  for (const Tally& t : tallies) total.add(t);  // block order
  GrainStats s;
  s.rays = o.rays;
  s.hits = total.hits;
  s.radius_mm = o.radius_mm;
  s.absorption_per_mm = o.absorption_per_mm;
  s.ior = o.ior;
  const double n = double(o.rays), p = double(total.hits) / n;
  s.hit_probability = p;
  s.hit_probability_stderr = std::sqrt(std::max(0.0, p * (1 - p) / n));
  require(total.hits > 0, "grain: no ray met the grain (a degenerate mesh?)");
  const double hits = double(total.hits);
  s.albedo = 1 - total.absorbed / hits;
  double out = 0;
  for (double v : total.phase) out += v;
  require(out > 0,
          "grain: no light leaves the grain (absorption_per_mm too high to tabulate a phase function)");
  s.phase = PhaseFunction::tabulated(total.phase);
  s.phase_table = s.phase.table();
  s.g = s.phase.mean_cosine();
  for (int k = 0; k < kMaxOrders; ++k) {
    double e = 0;
    std::vector<double> h(total.by_order[std::size_t(k)].size());
    for (std::size_t i = 0; i < h.size(); ++i) {
      h[i] = total.by_order[std::size_t(k)][i] / hits;
      e += h[i];
    }
    s.order_energy.push_back(e);
    s.order_phase.push_back(std::move(h));
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

Medium medium_from_grain(const GrainStats& grain, double packing, double radius_mm,
                         ExtinctionFormula formula) {
  require(std::isfinite(packing) && packing > 0 && packing < kMaxSpherePacking, "packing", packing,
          "must be in (0, 0.74): 0.7405 is the densest packing of spheres");
  require(std::isfinite(radius_mm) && radius_mm > 0, "grain_radius_mm", radius_mm, "must be finite and > 0");
  require(grain.hit_probability > 0, "grain.hit_probability", grain.hit_probability, "must be > 0");
  Medium m;
  const double point = 3 * packing * grain.hit_probability / (4 * radius_mm);  // n P_hit pi r^2
  m.sigma_t_per_mm = formula == ExtinctionFormula::kPointTheory ? point : point / (1 - packing);
  m.albedo = std::clamp(grain.albedo, 0.0, 1.0);
  m.phase = grain.phase;
  return m;
}

}  // namespace appfab::granular
