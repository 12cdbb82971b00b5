// The fitting interval [r0, r1] of spec §3.5.2 (eq. 3.9, Fig. 3.5): the one rule that the
// calibration pipeline (calibration::measure_session, which stores it in the measurement) and the
// single-material fit (fit::find_fit_range, for measurements without a stored range) both use.
//
// Contract
//   find_fit_range(r_mm, value, sigma, options) over one radial profile (r_mm increasing, mm; value
//   R̄_d(r) in any scale; sigma its 1σ in the same scale, >= 0):
//   1. Usable samples: from the first sample with r > 0 and value > max(0, min_snr · sigma), the
//      contiguous run of such samples (the profile ends where it sinks into the noise; samples
//      beyond the first that does are not used, so noise that happens to rise above the threshold
//      does not bias the tail).
//   2. y_i = log(r_i R̄_d(r_i)), which eq. 3.8 makes a straight line in r, with a per-sample
//      allowance a_i² = tolerance² + (noise_k · sigma_i / value_i)² (sigma_i / value_i is the 1σ of
//      y_i): the weighted least-squares line (weights 1/a_i²) over the window and its normalised
//      RMS deviation q = sqrt((1/n) Σ (y_i − line)² / a_i²).
//   3. The window is accepted when q <= 1 and neither end sample deviates by more than
//      max_end_deviation allowances (|y_i − line| / a_i): the RMS alone would let a sharp near-source
//      excess over a few samples of a long profile pass. Otherwise drop the end sample (first or
//      last) with the larger normalised deviation, as long as the window keeps min_samples samples
//      and min_length_mm of radius after the drop. With sigma = 0 this is "shrink until the RMS of
//      the line is within tolerance and its ends within twice that"; with noise it asks the scatter
//      about the line to be explained by the noise and the tolerance together (noise alone gives
//      q ≈ 1/sqrt(1 + tolerance²/σ_y²) < 1; an end sample beyond 2 allowances costs one more drop).
//   O(n): the window's weighted sums are updated per dropped sample and recomputed from scratch
//   whenever the window has halved since the last recomputation (rounding ~1e-12 relative).
//   Returns found = false with `source` saying why when fewer than min_samples samples are usable,
//   or when the line does not fit within tolerance at the shortest window allowed (the range is then
//   still that window, for a caller that wants it; found tells whether the rule was met).
//   Defaults (the one place they are stated; docs/fit.md): min_snr 5 (a sample's log has a 1σ of at
//   most 0.2 and a bias below 2 %), tolerance 0.08 (natural-log units: on the virtual bench's
//   MC-rendered samples 0.05 let the physical curvature of thin and thick slabs drop the precise
//   first millimetres and fit 2 mm of tail, mfp off by up to 34 %; 0.08 kept every band within 6 %,
//   docs/fit_validation.md), noise_k 1,
//   max_end_deviation 2, min_samples 10,
//   min_length_mm 3 (§3.5.1: "the smallest measurable profile is at least 3 mm long").
//   Errors: Error(kInvalidArgument) naming the option for bad options, or when the three vectors
//   differ in length.
#pragma once

#include <array>
#include <span>
#include <string>

namespace appfab::optics {

struct FitRangeOptions {
  double min_snr = 5.0;            // usable samples: value > min_snr · sigma
  double tolerance = 0.08;         // allowed RMS of log(r R) about the line beyond the noise (natural log)
  double noise_k = 1.0;            // allowance per sample: tolerance ⊕ noise_k · sigma_log (in quadrature)
  double max_end_deviation = 2.0;  // the end samples' |residual| / allowance
  int min_samples = 10;            // the window keeps at least this many samples
  double min_length_mm = 3.0;      // ... and at least this length of radius
  void validate() const;
};

struct FitRange {
  bool found = false;
  std::array<double, 2> range_mm{0, 0};
  std::string source;       // "auto", or why no range was found
  double slope_per_mm = 0;  // of log(r R̄_d) over the range (≈ −sqrt(σ_a/D), eq. 3.8)
  double rms = 0;           // normalised RMS deviation q of the window (<= 1 when found)
  double max_residual = 0;  // largest |log residual| about the line in the window (natural log)
  std::size_t samples = 0;  // in the window
};

FitRange find_fit_range(std::span<const double> r_mm, std::span<const double> value,
                        std::span<const double> sigma, const FitRangeOptions& options);

}  // namespace appfab::optics
