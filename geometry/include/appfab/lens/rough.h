// Rough refraction: the GGX microfacet BTDF of Walter, Marschner, Li & Torrance 2007 ("Microfacet
// models for refraction through rough surfaces", EGSR), for predicting how a machined or printed lens
// surface degrades the view (spec App. B, Fig. B.2; §4.6).
//
// Contract
//   Directions are unit vectors; n is the macro-surface's unit normal, pointing into the incident
//   medium (out of the lens, n_z > 0 for the top surface); α (alpha) > 0 is the GGX roughness
//   (α → 0: a smooth surface).
//   ggx_d(cos_m, α): the GGX normal distribution D(m) (Walter et al. eq. 33) of a microfacet normal at
//     angle θ_m from n: α² / (π cos⁴θ_m (α² + tan²θ_m)²) for cos_m > 0, else 0. Normalised so that
//     ∫ D(m) cos θ_m dω_m = 1 over the hemisphere.
//   ggx_g1(cos_v, v_dot_m, α): Smith's monodirectional shadowing-masking G1 (eq. 34),
//     2 / (1 + sqrt(1 + α² tan²θ_v)) where (v·m)/(v·n) > 0, else 0.
//   sample_ggx_normal(n, α, u1, u2): a microfacet normal drawn with density D(m)|m·n| (eq. 35–36:
//     θ_m = atan(α sqrt(u1 / (1 − u1))), φ_m = 2π u2), for u1, u2 in [0, 1).
//   rough_refract(d, n, α, η_from, η_to, u1, u2, fresnel, *t, *weight): one sample of the rough
//     interface for the incident direction d (propagation, d·n < 0): a microfacet normal m from
//     sample_ggx_normal, refraction through m (Snell), and the sample weight of eq. 41,
//       w = |d·m| G1(−d, m) G1(t, −m) / (|d·n| |m·n|)   (G = G1·G1, Walter et al. eq. 23),
//     times the Fresnel transmittance through m when `fresnel` (the unbiased estimator of the BTDF
//     integral with the reflection lobe discarded). False (weight 0) when the sample is lost: total
//     internal reflection at m, d facing m's back, or t not crossing the macro-surface.
//   Errors: none (pure functions); callers validate α.
#pragma once

#include "appfab/lens/optics.h"

namespace appfab::lens {

double ggx_d(double cos_m, double alpha);
double ggx_g1(double cos_v, double v_dot_m, double alpha);
Vec3 sample_ggx_normal(const Vec3& n, double alpha, double u1, double u2);
bool rough_refract(const Vec3& d, const Vec3& n, double alpha, double eta_from, double eta_to, double u1,
                   double u2, bool fresnel, Vec3* t, double* weight);

}  // namespace appfab::lens
