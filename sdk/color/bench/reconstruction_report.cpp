// bench_color_reconstruction — how well each spectral reconstruction method recovers spectra from
// the instrument's band values, in ΔE00 (docs/colour.md, "Choosing the reconstruction").
//
//   bench_color_reconstruction [--fwhm-nm 20] [--noise 0.003] [--seed 1] [--svg out.svg] [--png out.png]
//
// Training: the even-indexed half of the Munsell set (data/color/munsell_nickerson.csv). Tests: the
// odd-indexed half (held back) and the Vrhel set (a different set). Bands: Gaussians of --fwhm-nm at
// the reference bench's centres 450, 500, 550, 600, 650 nm (data/device/default.json). For every
// test spectrum r: band values v = H r (+ Gaussian noise of standard deviation --noise per band in
// the "noisy" rows, seeded), r̂ = reconstruct(v), ΔE00 between the Lab of r and of r̂ under each
// illuminant (both through the same tristimulus weights on the 400–700 nm grid). Prints mean, p95
// and max ΔE00 and cond(·) per method; --svg plots a few Vrhel spectra and their reconstructions;
// --png writes every Vrhel surface as a swatch under D65, measured (left half) beside its default
// reconstruction from noise-free bands (right half), 10 per row, sRGB.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/difference.h"
#include "appfab/color/reconstruction.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/color/srgb.h"
#include "appfab/core/error.h"
#include "appfab/io/plot.h"
#include "appfab/io/png.h"

using namespace appfab;
using namespace appfab::color;

namespace {

struct Stats {
  double mean = 0, p95 = 0, max = 0;
};

Stats stats(std::vector<double> e) {
  std::sort(e.begin(), e.end());
  Stats s;
  for (double v : e) s.mean += v;
  s.mean /= double(e.size());
  s.p95 = e[std::size_t(0.95 * double(e.size() - 1) + 0.5)];
  s.max = e.back();
  return s;
}

std::vector<double> as_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Stats evaluate(const Reconstructor& r, const Eigen::MatrixXd& test, const TristimulusWeights& w, double noise,
               unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> de;
  for (Eigen::Index i = 0; i < test.cols(); ++i) {
    Eigen::VectorXd v = r.responses().apply(test.col(i));
    if (noise > 0)
      for (Eigen::Index b = 0; b < v.size(); ++b) v(b) += noise * gauss(rng);
    const Eigen::VectorXd est = r.reconstruct(v);
    de.push_back(ciede2000(w.lab(as_vector(test.col(i))), w.lab(as_vector(est))));
  }
  return stats(de);
}

double arg(int argc, char** argv, const char* name, double fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atof(argv[i + 1]);
  return fallback;
}

}  // namespace

int main(int argc, char** argv) try {
  const double fwhm = arg(argc, argv, "--fwhm-nm", kDefaultBandFwhmNm);
  const double noise = arg(argc, argv, "--noise", 0.003);
  const unsigned seed = unsigned(arg(argc, argv, "--seed", 1));
  std::string svg, png;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--svg") == 0) svg = argv[i + 1];
    if (std::strcmp(argv[i], "--png") == 0) png = argv[i + 1];
  }

  const BandResponses h = gaussian_band_responses({450, 500, 550, 600, 650}, fwhm);
  const Eigen::MatrixXd munsell = reflectance_set("munsell"), vrhel = reflectance_set("vrhel");
  Eigen::MatrixXd train(munsell.rows(), (munsell.cols() + 1) / 2), held(munsell.rows(), munsell.cols() / 2);
  for (Eigen::Index i = 0; i < munsell.cols(); ++i)
    (i % 2 == 0 ? train.col(i / 2) : held.col(i / 2)) = munsell.col(i);

  struct Method {
    std::string name;
    ReconstructionOptions options;
  };
  std::vector<Method> methods;
  for (int k : {3, 4, 5}) {
    ReconstructionOptions o;
    o.method = ReconstructionMethod::kBasis;
    o.basis_size = k;
    methods.push_back({"basis k=" + std::to_string(k), o});
  }
  for (double s2 : {1e-6, 1e-5, 1e-4}) {
    ReconstructionOptions o;
    o.method = ReconstructionMethod::kWiener;
    o.noise_variance = s2;
    char name[64];
    std::snprintf(name, sizeof name, "wiener s2=%g", s2);
    methods.push_back({name, o});
  }
  const ReconstructionOptions defaults;
  std::printf(
      "bands 450 500 550 600 650 nm, Gaussian FWHM %g nm; train: %ld Munsell (even), tests: %ld Munsell "
      "(odd, held back), %ld Vrhel; noisy rows: band noise sd %g (seed %u)\n",
      fwhm, long(train.cols()), long(held.cols()), long(vrhel.cols()), noise, seed);
  std::printf("default: %s (k=%d, s2=%g)\n\n", std::string(method_name(defaults.method)).c_str(),
              defaults.basis_size, defaults.noise_variance);
  std::vector<Reconstructor> trained;
  for (const Method& m : methods) trained.push_back(Reconstructor::train(h, train, m.options));
  for (std::size_t i = 0; i < methods.size(); ++i) {
    // Noise gain: a band-noise vector of norm e moves the spectrum (61 samples) by at most ||R||_2 e.
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(trained[i].matrix());
    std::printf("%-16s cond %-8.3g noise gain ||R||_2 = %.2f\n", methods[i].name.c_str(),
                trained[i].condition_number(), svd.singularValues()(0));
  }
  std::printf("\n");
  std::printf("%-16s %-11s %-6s | %-26s | %-22s\n", "method", "illuminant", "noise",
              "Munsell held back: mean p95 max", "Vrhel: mean p95 max");
  for (const char* ill : {"D65", "A", "planck:4700"}) {
    const TristimulusWeights w = tristimulus_weights(illuminant(ill), h.wavelengths_nm);
    for (double nz : {0.0, noise})
      for (std::size_t i = 0; i < methods.size(); ++i) {
        const Stats a = evaluate(trained[i], held, w, nz, seed), b = evaluate(trained[i], vrhel, w, nz, seed);
        std::printf("%-16s %-11s %-6g | %6.3f %6.3f %7.3f          | %6.3f %6.3f %7.3f\n",
                    methods[i].name.c_str(), ill, nz, a.mean, a.p95, a.max, b.mean, b.p95, b.max);
      }
  }
  if (!svg.empty()) {
    SvgPlot plot("Vrhel spectra from 5 bands (Munsell-trained)", "wavelength (nm)", "reflectance factor");
    const Reconstructor basis = Reconstructor::train(h, train, methods[2].options);
    const Reconstructor wiener = Reconstructor::train(h, train, methods[4].options);
    const std::vector<std::string> colours{"#1f77b4", "#d62728", "#2ca02c"};
    int n = 0;
    for (Eigen::Index i : {Eigen::Index(3), Eigen::Index(60), Eigen::Index(120)}) {
      const Eigen::VectorXd v = h.apply(vrhel.col(i));
      const std::string c = colours[std::size_t(n++)];
      plot.add({"Vrhel #" + std::to_string(i) + " measured",
                h.wavelengths_nm,
                as_vector(vrhel.col(i)),
                {},
                c,
                false});
      plot.add({"basis k=5", h.wavelengths_nm, as_vector(basis.reconstruct(v)), {}, c, true});
      plot.add({"Wiener", h.wavelengths_nm, as_vector(wiener.reconstruct(v)), {}, "#7f7f7f", true});
    }
    plot.set_y_range(0, 1);
    plot.write(svg);
    std::printf("\nwrote %s\n", svg.c_str());
  }
  if (!png.empty()) {
    const Reconstructor r = Reconstructor::train(h, train, defaults);
    const TristimulusWeights w = tristimulus_weights(illuminant("D65"), h.wavelengths_nm);
    const int cell = 48, cols = 10, rows = int((vrhel.cols() + cols - 1) / cols);
    ImageF img(cols * cell, rows * cell, 3, 1.0f);
    for (Eigen::Index i = 0; i < vrhel.cols(); ++i) {
      const Eigen::VectorXd est = r.reconstruct(h.apply(vrhel.col(i)));
      const SrgbColour a = xyz_to_srgb(w.xyz(as_vector(vrhel.col(i))), w.white),
                       b = xyz_to_srgb(w.xyz(as_vector(est)), w.white);
      const int x0 = int(i % cols) * cell, y0 = int(i / cols) * cell;
      for (int y = 2; y < cell - 2; ++y)
        for (int x = 2; x < cell - 2; ++x) {
          const Rgb& c = x < cell / 2 ? a.encoded : b.encoded;
          img.at(x0 + x, y0 + y, 0) = float(c.r);
          img.at(x0 + x, y0 + y, 1) = float(c.g);
          img.at(x0 + x, y0 + y, 2) = float(c.b);
        }
    }
    write_png(png, img);
    std::printf("wrote %s\n", png.c_str());
  }
  return 0;
} catch (const appfab::Error& e) {
  std::fprintf(stderr, "bench_color_reconstruction: error: %s\n", e.what());
  return 1;
}
