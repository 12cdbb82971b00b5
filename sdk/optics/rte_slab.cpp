// Discrete-ordinates eigen-solution of the slab RTE (rte_slab.h).
#include "appfab/optics/rte_slab.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/core/error.h"
#include "appfab/optics/fresnel.h"
#include "gauss_legendre.h"

namespace appfab::optics {
namespace {

// Legendre polynomials P_0..P_L at x.
std::vector<double> legendre(int L, double x) {
  std::vector<double> p(L + 1);
  p[0] = 1;
  if (L >= 1) p[1] = x;
  for (int l = 2; l <= L; ++l) p[l] = ((2 * l - 1) * x * p[l - 1] - (l - 1) * p[l - 2]) / l;
  return p;
}

// Azimuth-averaged HG phase function, normalised (1/2) ∫ p0 dmu' = 1.
double p0(double g, int L, const std::vector<double>& pa, const std::vector<double>& pb) {
  double s = 0, gl = 1;
  for (int l = 0; l <= L; ++l, gl *= g) s += (2 * l + 1) * gl * pa[l] * pb[l];
  return s;
}

double critical_cos(double eta_inside, double eta_outside) {
  if (eta_inside <= eta_outside) return 0;
  const double s = eta_outside / eta_inside;
  return std::sqrt(1 - s * s);
}

}  // namespace

void RteMedium::validate() const {
  require(albedo >= 0 && albedo < 1, "albedo", albedo, "must be in [0, 1)");
  require(g > -1 && g < 1, "g", g, "must be in (-1, 1)");
  require(std::isfinite(eta) && eta > 0, "eta", eta, "must be > 0");
  require(std::isfinite(eta_above) && eta_above > 0, "eta_above", eta_above, "must be > 0");
  require(std::isfinite(eta_below) && eta_below > 0, "eta_below", eta_below, "must be > 0");
  require(mu0 > 0 && mu0 <= 1, "mu0", mu0, "must be in (0, 1]");
  require(quadrature_points >= 2 && quadrature_points <= 256, "quadrature_points", quadrature_points,
          "must be in [2, 256]");
}

RteSolver::RteSolver(const RteMedium& medium) : m_(medium) {
  m_.validate();
  // Angular panels split at the critical cosines; sqrt onset removed by mu = a + (b - a) t^2.
  std::vector<double> breaks = {0.0, 1.0};
  for (double mc : {critical_cos(m_.eta, m_.eta_above), critical_cos(m_.eta, m_.eta_below)}) {
    if (mc > 1e-9 && mc < 1 - 1e-9) breaks.push_back(mc);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end(), [](double a, double b) { return b - a < 1e-12; }),
               breaks.end());
  const GaussLegendre gl = gauss_legendre(m_.quadrature_points);
  std::vector<double> mu, c;
  for (std::size_t p = 0; p + 1 < breaks.size(); ++p) {
    const double a = breaks[p], b = breaks[p + 1];
    const bool onset = a > 0;  // a critical cosine: Fresnel ~ 1 - sqrt(mu - a)
    for (std::size_t q = 0; q < gl.x.size(); ++q) {
      const double t = gl.x[q];
      if (onset) {
        mu.push_back(a + (b - a) * t * t);
        c.push_back(gl.w[q] * 2 * (b - a) * t);
      } else {
        mu.push_back(a + (b - a) * t);
        c.push_back(gl.w[q] * (b - a));
      }
    }
  }
  const int N = int(mu.size());
  mu_ = Eigen::Map<Eigen::VectorXd>(mu.data(), N);
  c_ = Eigen::Map<Eigen::VectorXd>(c.data(), N);
  Rtop_.resize(N);
  Rbot_.resize(N);
  for (int i = 0; i < N; ++i) {
    Rtop_[i] = fresnel_reflectance(m_.eta, m_.eta_above, mu_[i]);
    Rbot_[i] = fresnel_reflectance(m_.eta, m_.eta_below, mu_[i]);
  }
  Rt0_ = fresnel_reflectance(m_.eta, m_.eta_above, m_.mu0);
  Rb0_ = fresnel_reflectance(m_.eta, m_.eta_below, m_.mu0);

  // Legendre order: exact for the quadrature (degree < 2 N_panel per panel); isotropic needs only l = 0.
  const int L = m_.g == 0 ? 0 : std::min(2 * m_.quadrature_points - 1, 400);
  std::vector<std::vector<double>> Pp(N), Pm(N);
  for (int i = 0; i < N; ++i) {
    Pp[i] = legendre(L, mu_[i]);
    Pm[i] = legendre(L, -mu_[i]);
  }
  // d/dtau [I+; I-] = M [I+; I-] + S q,  S = diag(1/mu, -1/mu).
  const double h = m_.albedo / 2;
  M_.setZero(2 * N, 2 * N);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      const double same = h * c_[j] * p0(m_.g, L, Pp[i], Pp[j]);   // p0(mu_i, mu_j)
      const double cross = h * c_[j] * p0(m_.g, L, Pp[i], Pm[j]);  // p0(mu_i, -mu_j)
      M_(i, j) = same / mu_[i];
      M_(i, N + j) = cross / mu_[i];
      M_(N + i, j) = -cross / mu_[i];
      M_(N + i, N + j) = -same / mu_[i];
    }
    M_(i, i) -= 1 / mu_[i];
    M_(N + i, N + i) += 1 / mu_[i];
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(M_);
  require(es.info() == Eigen::Success, "RteSolver: eigen-decomposition failed");
  std::vector<int> order(2 * N);
  for (int i = 0; i < 2 * N; ++i) order[i] = i;
  const Eigen::VectorXcd ev = es.eigenvalues();
  std::sort(order.begin(), order.end(), [&](int a, int b) { return ev[a].real() < ev[b].real(); });
  k_.resize(2 * N);
  X_.resize(2 * N, 2 * N);
  for (int n = 0; n < 2 * N; ++n) {
    const auto lambda = ev[order[n]];
    if (std::fabs(lambda.imag()) > 1e-8 * (1 + std::fabs(lambda.real()))) {
      throw Error(ErrorCode::kNumerical, "RteSolver: complex eigenvalue in the discrete-ordinates system");
    }
    k_[n] = lambda.real();
    X_.col(n) = es.eigenvectors().col(order[n]).real();
  }
  if (!(k_[N - 1] < 0 && k_[N] > 0)) {
    throw Error(ErrorCode::kNumerical, "RteSolver: eigenvalues do not split into decaying/growing pairs");
  }
  // Particular solutions for the first-scattered source of the down- and up-going collimated beams:
  // Q = a/(4 pi mu0) p0(mu, +-mu0) e^{-+tau/mu0}.
  const std::vector<double> P0p = legendre(L, m_.mu0), P0m = legendre(L, -m_.mu0);
  Eigen::VectorXd qd(2 * N), qu(2 * N);
  const double s = m_.albedo / (4 * std::numbers::pi * m_.mu0);
  for (int i = 0; i < N; ++i) {
    qd[i] = s * p0(m_.g, L, Pp[i], P0p) / mu_[i];
    qd[N + i] = -s * p0(m_.g, L, Pm[i], P0p) / mu_[i];
    qu[i] = s * p0(m_.g, L, Pp[i], P0m) / mu_[i];
    qu[N + i] = -s * p0(m_.g, L, Pm[i], P0m) / mu_[i];
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2 * N, 2 * N);
  Zd_ = -(M_ + I / m_.mu0).fullPivLu().solve(qd);  // (M + 1/mu0) Z = -S q for Z e^{-tau/mu0}
  Zu_ = -(M_ - I / m_.mu0).fullPivLu().solve(qu);  // (M - 1/mu0) Z = -S q for Z e^{+tau/mu0}
}

RteResult RteSolver::solve(double tau_d) const {
  require(!std::isnan(tau_d) && tau_d > 0, "optical_thickness", tau_d, "must be > 0 (or +inf)");
  const int N = int(mu_.size());
  const double mu0 = m_.mu0;
  RteResult r;
  Eigen::VectorXd I0;  // intensities at tau = 0 (top), [I+; I-]
  if (!std::isfinite(tau_d)) {
    // Decaying modes only; top boundary I+ = Rtop I-.
    Eigen::MatrixXd A(N, N);
    Eigen::VectorXd b(N);
    for (int i = 0; i < N; ++i) {
      for (int n = 0; n < N; ++n) A(i, n) = X_(i, n) - Rtop_[i] * X_(N + i, n);
      b[i] = -(Zd_[i] - Rtop_[i] * Zd_[N + i]);
    }
    const Eigen::VectorXd alpha = A.fullPivLu().solve(b);
    I0 = X_.leftCols(N) * alpha + Zd_;
  } else {
    const double e1 = std::exp(-tau_d / mu0);
    const double Sd = 1 / (1 - Rt0_ * Rb0_ * e1 * e1);  // collimated multiple bounces
    const double up_amp = Rb0_ * e1 * e1 * Sd;          // up-beam: up_amp e^{+tau/mu0}
    r.unscattered_reflectance = (1 - Rt0_) * up_amp;
    r.unscattered_transmittance = (1 - Rb0_) * e1 * Sd;
    // Unknowns: alpha_n (n < N, modes e^{k tau}) and beta_n (n >= N, modes e^{k (tau - tau_d)}).
    Eigen::MatrixXd A(2 * N, 2 * N);
    Eigen::VectorXd b(2 * N);
    Eigen::VectorXd scale_top(2 * N), scale_bot(2 * N);  // mode amplitudes at tau = 0 and tau = tau_d
    for (int n = 0; n < 2 * N; ++n) {
      scale_top[n] = n < N ? 1.0 : std::exp(-k_[n] * tau_d);
      scale_bot[n] = n < N ? std::exp(k_[n] * tau_d) : 1.0;
    }
    // particular solution at top and bottom
    const Eigen::VectorXd Pt = Zd_ * Sd + Zu_ * up_amp;
    const Eigen::VectorXd Pb = Zd_ * (Sd * e1) + Zu_ * (Rb0_ * e1 * Sd);
    for (int i = 0; i < N; ++i) {
      for (int n = 0; n < 2 * N; ++n) {
        A(i, n) = scale_top[n] * (X_(i, n) - Rtop_[i] * X_(N + i, n));      // top: I+ - Rt I- = 0
        A(N + i, n) = scale_bot[n] * (X_(N + i, n) - Rbot_[i] * X_(i, n));  // bottom: I- - Rb I+ = 0
      }
      b[i] = -(Pt[i] - Rtop_[i] * Pt[N + i]);
      b[N + i] = -(Pb[N + i] - Rbot_[i] * Pb[i]);
    }
    const Eigen::VectorXd coef = A.fullPivLu().solve(b);
    I0 = X_ * (scale_top.asDiagonal() * coef) + Pt;
    const Eigen::VectorXd Id = X_ * (scale_bot.asDiagonal() * coef) + Pb;
    double T = 0;
    for (int i = 0; i < N; ++i) T += c_[i] * mu_[i] * (1 - Rbot_[i]) * Id[i];
    r.diffuse_transmittance = 2 * std::numbers::pi * T;
  }
  double R = 0;
  for (int i = 0; i < N; ++i) R += c_[i] * mu_[i] * (1 - Rtop_[i]) * I0[N + i];
  r.diffuse_reflectance = 2 * std::numbers::pi * R;
  if (!std::isfinite(r.diffuse_reflectance) || !std::isfinite(r.diffuse_transmittance)) {
    throw Error(ErrorCode::kNumerical,
                "RteSolver: non-finite solution at optical_thickness = " + nlohmann::json(tau_d).dump());
  }
  return r;
}

}  // namespace appfab::optics
