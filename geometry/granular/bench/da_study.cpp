// The diffusion switch's bias against pure VPT (spec §5.3–5.4), per albedo, anisotropy and shape, in
// total and radially, with the cost of each (events per photon): the table of docs/granular.md.
// Run: nice build/release/bin/granular_da_study [photons_vpt] [photons_da]   (markdown on stdout)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "appfab/granular/diffusion.h"
#include "appfab/granular/vpt.h"

using namespace appfab::granular;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Shape_ {
  const char* name;
  Shape shape;
};

void row(const char* shape_name, const Shape& shape, double albedo, double g, double k, bool shift,
         std::uint64_t n_vpt, std::uint64_t n_da) {
  Medium m;
  m.sigma_t_per_mm = 1;
  m.albedo = albedo;
  m.phase = PhaseFunction::henyey_greenstein(g);
  const DiffusionParams p = DiffusionParams::from(1, albedo, g);
  VptOptions o;
  o.r_bins = 4;
  o.r_max_mm = 20 / p.sigma_t_reduced_per_mm;  // rings of 5 reduced mean free paths
  o.photons = n_vpt;
  o.seed = 1;
  const VptResult ref = run_vpt(shape, m, Beam{}, o);
  o.photons = n_da;
  o.seed = 2;
  o.diffusion.enabled = true;
  o.diffusion.distance_scale = k;
  o.diffusion.shift_source = shift;
  const VptResult da = run_vpt(shape, m, Beam{}, o);
  const double bias = 100 * (da.reflectance - ref.reflectance) / ref.reflectance;
  const double sig = 100 * std::hypot(da.reflectance_stderr, ref.reflectance_stderr) / ref.reflectance;
  std::printf("| %s | %.4f | %.2f | %g%s | %.5f ± %.5f | %.5f ± %.5f | %+.2f ± %.2f |", shape_name, albedo, g,
              k, shift ? " (shifted)" : "", ref.reflectance, ref.reflectance_stderr, da.reflectance,
              da.reflectance_stderr, bias, sig);
  for (std::size_t b = 0; b < ref.R_per_mm2.size(); ++b) {
    const double rb = ref.R_per_mm2[b], db = da.R_per_mm2[b];
    if (rb > 0) {
      std::printf(" %+.1f ± %.1f |", 100 * (db - rb) / rb,
                  100 * std::hypot(ref.R_stderr[b], da.R_stderr[b]) / rb);
    } else {
      std::printf(" – |");
    }
  }
  std::printf(" %.0f | %.1f | %.2f |\n", ref.events_per_photon, da.events_per_photon, da.da_per_photon);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t n_vpt = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 40000;
  const std::uint64_t n_da = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 200000;
  std::printf(
      "VPT %llu photons, VPT+DA %llu photons, sigma_t = 1/mm, normal pencil beam; radial columns: "
      "rings of 5 reduced mean free paths (1/sigma'_t) from the entry point.\n\n",
      (unsigned long long)n_vpt, (unsigned long long)n_da);
  std::printf(
      "| shape | albedo | g | k (k d_DA) | R VPT | R VPT+DA | bias %% | ring 0–5 %% | 5–10 %% | 10–15 %% | "
      "15–20 %% "
      "| VPT events/photon | DA events/photon | DA evals/photon |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (double g : {0.0, 0.5, 0.75}) {
    for (double albedo : {0.99, 0.999, 0.9999}) {
      const DiffusionParams p = DiffusionParams::from(1, albedo, g);
      const double mfp = 1 / p.sigma_t_reduced_per_mm;
      row("half-space", SlabShape{kInf}, albedo, g, 1, false, n_vpt, n_da);
      row("slab 10/σ'_t", SlabShape{10 * mfp}, albedo, g, 1, false, n_vpt, n_da);
      row("sphere R = 10/σ'_t", SphereShape{10 * mfp}, albedo, g, 1, false, n_vpt, n_da);
    }
  }
  for (double k : {1.0, 2.0, 4.0}) row("half-space", SlabShape{kInf}, 0.999, 0.75, k, false, n_vpt, n_da);
  for (double k : {1.0, 2.0}) row("half-space", SlabShape{kInf}, 0.999, 0.75, k, true, n_vpt, n_da);
  return 0;
}
