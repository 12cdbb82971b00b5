// The tabulated diffuse reflectance rho (rho_table.h): build, file I/O, node derivatives, inverse.
#include "appfab/optics/rho_table.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "appfab/core/blocks.h"
#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/paths.h"
#include "appfab/core/progress.h"
#include "appfab/core/version.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/rte_slab.h"

namespace appfab::optics {
namespace {

constexpr const char* kFormat = "appfab.rho_table";
constexpr int kVersion = 1;

std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> g;
  const int n = int(std::lround((hi - lo) / step)) + 1;
  for (int i = 0; i < n; ++i) g.push_back(i + 1 == n ? hi : lo + i * step);
  return g;
}

// 4th-order finite-difference first derivative on a uniform grid (5-point stencils; one-sided at ends).
std::vector<double> derivative(const std::vector<double>& f, double h) {
  const int n = int(f.size());
  std::vector<double> d(n, 0.0);
  if (n < 5) {
    for (int i = 0; i < n; ++i) {
      const int a = std::max(0, i - 1), b = std::min(n - 1, i + 1);
      d[i] = b > a ? (f[b] - f[a]) / ((b - a) * h) : 0.0;
    }
    return d;
  }
  for (int i = 0; i < n; ++i) {
    if (i >= 2 && i <= n - 3) {
      d[i] = (-f[i + 2] + 8 * f[i + 1] - 8 * f[i - 1] + f[i - 2]) / (12 * h);
    } else if (i == 0) {
      d[i] = (-25 * f[0] + 48 * f[1] - 36 * f[2] + 16 * f[3] - 3 * f[4]) / (12 * h);
    } else if (i == 1) {
      d[i] = (-3 * f[0] - 10 * f[1] + 18 * f[2] - 6 * f[3] + f[4]) / (12 * h);
    } else if (i == n - 2) {
      d[i] = (3 * f[n - 1] + 10 * f[n - 2] - 18 * f[n - 3] + 6 * f[n - 4] - f[n - 5]) / (12 * h);
    } else {
      d[i] = (25 * f[n - 1] - 48 * f[n - 2] + 36 * f[n - 3] - 16 * f[n - 4] + 3 * f[n - 5]) / (12 * h);
    }
  }
  return d;
}

// A value in a message: 6 significant digits, not std::to_string's 309 digits of 1e308.
std::string g6(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

double round_sig(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return std::strtod(buf, nullptr);
}

}  // namespace

double rho_exit_normalization(double eta) { return 1 - fresnel_moment_2c1(1 / eta); }

namespace detail {
void validate_rho_arguments(double albedo, double optical_thickness) {
  require(std::isfinite(albedo) && albedo >= 0 && albedo < 1, "albedo", albedo, "must be in [0, 1)");
  require(!std::isnan(optical_thickness) && optical_thickness > 0, "optical_thickness", optical_thickness,
          "must be > 0 (+inf for semi-infinite)");
}
}  // namespace detail

void RhoTableSpec::validate() const {
  require(std::isfinite(eta) && eta >= 1 && eta <= 3, "eta", eta, "must be in [1, 3]");
  require(u_min < u_max && u_max <= 0 && u_min >= -12, "u_min", u_min, "need -12 <= u_min < u_max <= 0");
  require(v_min < v_max && v_min >= -8 && v_max <= 8, "v_min", v_min, "need -8 <= v_min < v_max <= 8");
  require(u_step > 0 && (u_max - u_min) / u_step >= 4 && (u_max - u_min) / u_step <= 2000, "u_step", u_step,
          "must give 5 to 2001 nodes");
  require(v_step > 0 && (v_max - v_min) / v_step >= 4 && (v_max - v_min) / v_step <= 2000, "v_step", v_step,
          "must give 5 to 2001 nodes");
  require(quadrature_points >= 4 && quadrature_points <= 128, "quadrature_points", quadrature_points,
          "must be in [4, 128]");
}

int RhoTable::cell(const std::vector<double>& g, double x) const {
  const double h = (g.back() - g.front()) / double(g.size() - 1);
  int i = int(std::floor((x - g.front()) / h));
  return std::clamp(i, 0, int(g.size()) - 2);
}

void RhoTable::prepare() {
  const std::size_t nu = u_.size(), nv = v_.size();
  require(nu >= 5 && nv >= 5, "rho table: needs at least 5 nodes per axis");
  require(f_.size() == nu * nv && finf_.size() == nu, "rho table: node count does not match the grid");
  const double hu = (u_.back() - u_.front()) / double(nu - 1), hv = (v_.back() - v_.front()) / double(nv - 1);
  fu_.assign(nu * nv, 0.0);
  fv_.assign(nu * nv, 0.0);
  fuv_.assign(nu * nv, 0.0);
  std::vector<double> col(nu), row(nv);
  for (std::size_t j = 0; j < nv; ++j) {
    for (std::size_t i = 0; i < nu; ++i) col[i] = f_[idx(int(i), int(j))];
    const auto d = derivative(col, hu);
    for (std::size_t i = 0; i < nu; ++i) fu_[idx(int(i), int(j))] = d[i];
  }
  for (std::size_t i = 0; i < nu; ++i) {
    for (std::size_t j = 0; j < nv; ++j) row[j] = f_[idx(int(i), int(j))];
    auto d = derivative(row, hv);
    for (std::size_t j = 0; j < nv; ++j) fv_[idx(int(i), int(j))] = d[j];
    for (std::size_t j = 0; j < nv; ++j) row[j] = fu_[idx(int(i), int(j))];
    d = derivative(row, hv);
    for (std::size_t j = 0; j < nv; ++j) fuv_[idx(int(i), int(j))] = d[j];
  }
  finf_u_ = derivative(finf_, hu);
}

RhoTable RhoTable::build(const RhoTableSpec& spec) { return build(spec, RhoBuildOptions{}); }

void RhoBuildOptions::validate() const {
  require(threads >= 0 && threads <= 1024, "threads", threads, "must be in [0, 1024] (0 = all)");
}

namespace {
constexpr const char* kCheckpointFormat = "appfab.rho_table_checkpoint";
constexpr int kCheckpointVersion = 1;

nlohmann::json spec_json(const RhoTableSpec& s) {
  return {{"eta", s.eta},       {"u_min", s.u_min},
          {"u_max", s.u_max},   {"u_step", s.u_step},
          {"v_min", s.v_min},   {"v_max", s.v_max},
          {"v_step", s.v_step}, {"quadrature_points", s.quadrature_points}};
}

// The rows a checkpoint holds ({row: nv values + the semi-infinite one}), after checking that it is a
// checkpoint of this very table.
std::map<int, std::vector<double>> read_checkpoint(const std::string& path, const RhoTableSpec& spec, int nu,
                                                   int nv) {
  const nlohmann::json j = read_json_file(path);
  check_header(j, path, kCheckpointFormat, kCheckpointVersion);
  const JsonField doc(j, path);
  const JsonField s = doc["spec"];
  const nlohmann::json want = spec_json(spec);
  for (auto it = want.begin(); it != want.end(); ++it) {
    const double have = s[it.key()].number(), expected = it.value().get<double>();
    if (have != expected)
      s[it.key()].fail(nlohmann::json(have).dump() + " differs from this build's " +
                       nlohmann::json(expected).dump() +
                       ": a checkpoint resumes only the same table (remove the file to start again)");
  }
  std::map<int, std::vector<double>> rows;
  const JsonField list = doc["rows"];
  for (std::size_t k = 0; k < list.size(); ++k) {
    const JsonField r = list[k];
    const int i = static_cast<int>(r["row"].integer(0, nu - 1));
    if (rows.count(i)) r["row"].fail(std::to_string(i) + ": row listed twice");
    std::vector<double> v = r["rho"].numbers(static_cast<std::size_t>(nv));
    v.push_back(r["rho_semi_infinite"].number());
    rows[i] = std::move(v);
  }
  return rows;
}

void write_checkpoint(const std::string& path, const RhoTableSpec& spec,
                      const std::map<int, std::vector<double>>& rows) {
  nlohmann::json doc;
  doc["format"] = kCheckpointFormat;
  doc["version"] = kCheckpointVersion;
  doc["spec"] = spec_json(spec);
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [i, v] : rows)
    list.push_back(
        {{"row", i}, {"rho", std::vector<double>(v.begin(), v.end() - 1)}, {"rho_semi_infinite", v.back()}});
  doc["rows"] = list;
  write_file_atomic(path, doc.dump() + "\n");
}
}  // namespace

RhoTable RhoTable::build(const RhoTableSpec& spec, const RhoBuildOptions& how) {
  spec.validate();
  how.validate();
  const BlockExecutor& executor = how.executor ? *how.executor : local_executor();
  RhoTable t;
  t.eta_ = spec.eta;
  t.quadrature_points_ = spec.quadrature_points;
  t.u_ = grid(spec.u_min, spec.u_max, spec.u_step);
  t.v_ = grid(spec.v_min, spec.v_max, spec.v_step);
  const int nu = int(t.u_.size()), nv = int(t.v_.size());
  const double norm = rho_exit_normalization(spec.eta);
  // Block = one albedo row: nv nodes and the semi-infinite value (deterministic, no random numbers).
  auto row = [&](int i) {
    RteMedium m;
    m.albedo = t.u_[i] >= 0 ? 0.0 : 1 - std::pow(10.0, t.u_[i]);
    m.eta = spec.eta;
    m.quadrature_points = spec.quadrature_points;
    const RteSolver solver(m);
    std::vector<double> v(std::size_t(nv) + 1);
    for (int j = 0; j < nv; ++j)
      v[j] = round_sig(solver.solve(std::pow(10.0, t.v_[j])).diffuse_reflectance / norm);
    v[nv] = round_sig(solver.solve(std::numeric_limits<double>::infinity()).diffuse_reflectance / norm);
    return v;
  };
  // Rows finished by an earlier run (read by the lead process, handed to all).
  std::map<int, std::vector<double>> done;
  if (!how.checkpoint_path.empty()) {
    const std::string bytes = executor.on_lead([&] {
      std::string packed;
      if (!std::filesystem::exists(how.checkpoint_path)) return packed;
      for (const auto& [i, v] : read_checkpoint(how.checkpoint_path, spec, nu, nv)) {
        std::vector<double> r = {double(i)};
        r.insert(r.end(), v.begin(), v.end());
        packed += pack_doubles(r);
      }
      return packed;
    });
    const std::vector<double> flat = unpack_doubles(bytes);
    for (std::size_t k = 0; k + std::size_t(nv) + 2 <= flat.size(); k += std::size_t(nv) + 2)
      done[int(flat[k])] = std::vector<double>(flat.begin() + std::ptrdiff_t(k + 1),
                                               flat.begin() + std::ptrdiff_t(k + nv + 2));
  }
  std::vector<int> todo;
  for (int i = 0; i < nu; ++i)
    if (!done.count(i)) todo.push_back(i);
  Progress progress("optics table: albedo rows", std::uint64_t(nu));
  progress.advance(std::uint64_t(nu) - todo.size());
  const int threads = how.threads > 0 ? how.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  // Waves of one row per thread and process; the checkpoint is rewritten after each.
  const std::size_t wave = std::size_t(threads) * std::size_t(std::max(1, executor.ranks()));
  for (std::size_t w0 = 0; w0 < todo.size(); w0 += wave) {
    const std::size_t w1 = std::min(todo.size(), w0 + wave);
    const std::vector<std::string> rows = executor.run(
        w1 - w0, threads, [&](std::size_t k) { return pack_doubles(row(todo[w0 + k])); }, &progress);
    for (std::size_t k = 0; k < rows.size(); ++k) done[todo[w0 + k]] = unpack_doubles(rows[k]);
    if (!how.checkpoint_path.empty() && w1 < todo.size())
      executor.on_lead([&] {
        write_checkpoint(how.checkpoint_path, spec, done);
        return std::string();
      });
  }
  progress.finish();
  t.f_.assign(std::size_t(nu) * nv, 0.0);
  t.finf_.assign(nu, 0.0);
  for (const auto& [i, v] : done) {
    for (int j = 0; j < nv; ++j) t.f_[t.idx(i, j)] = v[j];
    t.finf_[i] = v[nv];
  }
  t.prepare();
  return t;
}

void RhoTable::save(const std::string& path, const std::string& command) const {
  nlohmann::json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["provenance"] =
      "Generated by appfab " + std::string(version()) + " (git " + git_revision() + ") with `" + command +
      "`: discrete-ordinates eigen-solution of the slab RTE (sdk/optics/rte_slab.cpp), no Monte Carlo noise.";
  doc["convention"] =
      "rho = R_esc / (1 - 2 C1(1/eta)); R_esc = scattered power escaping the top per unit power entered at "
      "normal incidence; slab of index eta in air above and below, isotropic scattering with reduced albedo; "
      "see sdk/include/appfab/optics/rho_table.h and docs/optics.md";
  doc["eta"] = eta_;
  doc["eta_above"] = 1.0;
  doc["eta_below"] = 1.0;
  doc["quadrature_points"] = quadrature_points_;
  doc["exit_normalization"] = rho_exit_normalization(eta_);
  doc["u_log10_one_minus_albedo"] = {{"min", u_.front()}, {"max", u_.back()}, {"count", u_.size()}};
  doc["v_log10_optical_thickness"] = {{"min", v_.front()}, {"max", v_.back()}, {"count", v_.size()}};
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < nu(); ++i) {
    std::vector<double> r(f_.begin() + std::ptrdiff_t(idx(i, 0)),
                          f_.begin() + std::ptrdiff_t(idx(i, 0) + v_.size()));
    rows.push_back(r);
  }
  doc["rho"] = rows;
  doc["rho_semi_infinite"] = finf_;
  write_file_atomic(path, doc.dump() + "\n");
}

RhoTable RhoTable::load(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  check_header(j, path, kFormat, kVersion);
  const JsonField doc(j, path);
  RhoTable t;
  t.eta_ = doc["eta"].number();
  t.quadrature_points_ = doc.has("quadrature_points") ? doc["quadrature_points"].int32() : 0;
  t.provenance_ = doc.text_or("provenance", "");
  const JsonField U = doc["u_log10_one_minus_albedo"], V = doc["v_log10_optical_thickness"];
  const int nu = static_cast<int>(U["count"].integer(5, 1 << 20));
  const int nv = static_cast<int>(V["count"].integer(5, 1 << 20));
  const double umin = U["min"].number(), umax = U["max"].number();
  const double vmin = V["min"].number(), vmax = V["max"].number();
  if (!(umin < umax)) U.fail("empty grid range (min must be < max)");
  if (!(vmin < vmax)) V.fail("empty grid range (min must be < max)");
  for (int i = 0; i < nu; ++i) t.u_.push_back(i + 1 == nu ? umax : umin + (umax - umin) * i / (nu - 1));
  for (int k = 0; k < nv; ++k) t.v_.push_back(k + 1 == nv ? vmax : vmin + (vmax - vmin) * k / (nv - 1));
  const JsonField rows = doc["rho"];
  if (int(rows.size()) != nu)
    rows.fail("must have " + std::to_string(nu) + " rows, got " + std::to_string(rows.size()));
  for (int i = 0; i < nu; ++i) {
    const JsonField row = rows[static_cast<std::size_t>(i)];
    for (double x : row.numbers(static_cast<std::size_t>(nv))) t.f_.push_back(x);
  }
  for (std::size_t i = 0; i < t.f_.size(); ++i)
    if (t.f_[i] < 0)
      rows[i / static_cast<std::size_t>(nv)][i % static_cast<std::size_t>(nv)].fail(
          nlohmann::json(t.f_[i]).dump() + ": must be >= 0");
  t.finf_ = doc["rho_semi_infinite"].numbers(static_cast<std::size_t>(nu));
  t.prepare();
  return t;
}

RhoTable RhoTable::from_nodes(double eta, std::vector<double> u, std::vector<double> v,
                              std::vector<double> rho, std::vector<double> rho_semi_infinite) {
  RhoTable t;
  t.eta_ = eta;
  t.u_ = std::move(u);
  t.v_ = std::move(v);
  t.f_ = std::move(rho);
  t.finf_ = std::move(rho_semi_infinite);
  t.prepare();
  return t;
}

const RhoTable& RhoTable::builtin() {
  static const RhoTable table = load(data_path("optics/rho_table_eta1.41.json"));
  return table;
}

const std::vector<double>& RhoTable::shipped_etas() {
  // data/optics/rho_table_eta<eta>.json, each from `appfab optics table build --eta <eta>` (README there).
  static const std::vector<double> etas = {1.30, 1.35, 1.41, 1.45, 1.50, 1.55, 1.60};
  return etas;
}

std::string RhoTable::shipped_path(double eta) {
  std::ostringstream name;
  name << "optics/rho_table_eta" << std::fixed << std::setprecision(2) << eta << ".json";
  return data_path(name.str());
}

namespace {
constexpr double kEtaMatch = 1e-9;  // indices closer than this are the same index

bool same_grid(const RhoTable& a, const RhoTable& b) {
  if (a.nu() != b.nu() || a.nv() != b.nv()) return false;
  return std::abs(a.u(0) - b.u(0)) < 1e-12 && std::abs(a.u(a.nu() - 1) - b.u(b.nu() - 1)) < 1e-12 &&
         std::abs(a.v(0) - b.v(0)) < 1e-12 && std::abs(a.v(a.nv() - 1) - b.v(b.nv() - 1)) < 1e-12;
}
}  // namespace

const RhoTable& RhoTable::for_eta(double eta) {
  require(std::isfinite(eta) && eta >= 1 && eta <= 3, "eta", eta, "must be in [1, 3]");
  static std::mutex mutex;
  static std::vector<std::pair<double, std::unique_ptr<const RhoTable>>> cache;  // made tables, kept
  const std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [e, t] : cache)
    if (e == eta) return *t;
  const auto& etas = shipped_etas();
  // A shipped table: loaded once (1.41 is the built-in table itself).
  auto shipped = [&](std::size_t k) -> const RhoTable& {
    if (std::abs(etas[k] - 1.41) < kEtaMatch) return builtin();
    for (const auto& [e, t] : cache)
      if (e == etas[k]) return *t;
    cache.emplace_back(etas[k], std::make_unique<const RhoTable>(load(shipped_path(etas[k]))));
    return *cache.back().second;
  };
  for (std::size_t k = 0; k < etas.size(); ++k)
    if (std::abs(eta - etas[k]) < kEtaMatch) return shipped(k);
  std::unique_ptr<RhoTable> made;
  if (eta > etas.front() && eta < etas.back()) {
    // Node values interpolated in eta: cubic Lagrange through the 4 nearest shipped indices. The
    // bicubic patches and their node derivatives are linear in the node values, so this interpolates
    // the whole table.
    std::size_t k = 0;
    while (k + 2 < etas.size() && etas[k + 1] < eta) ++k;  // etas[k] < eta < etas[k + 1]
    const std::size_t first = std::min(k > 0 ? k - 1 : 0, etas.size() - 4);
    std::array<const RhoTable*, 4> t{};
    std::array<double, 4> w{};
    for (std::size_t i = 0; i < 4; ++i) {
      t[i] = &shipped(first + i);
      if (!same_grid(*t[i], *t[0]))
        throw Error(ErrorCode::kFormat, "'" + shipped_path(etas[first + i]) + "': its grid differs from '" +
                                            shipped_path(etas[first]) +
                                            "' (rebuild both with the same steps)");
      w[i] = 1;
      for (std::size_t j = 0; j < 4; ++j)
        if (j != i) w[i] *= (eta - etas[first + j]) / (etas[first + i] - etas[first + j]);
    }
    made = std::make_unique<RhoTable>(*t[0]);
    made->eta_ = eta;
    made->quadrature_points_ = t[0]->quadrature_points_;
    std::ostringstream prov;
    prov << "interpolated in eta (cubic Lagrange) between the shipped tables at eta" << std::fixed
         << std::setprecision(2);
    for (std::size_t i = 0; i < 4; ++i) prov << " " << etas[first + i];
    made->provenance_ = prov.str();
    for (std::size_t n = 0; n < made->f_.size(); ++n) {
      double x = 0;
      for (std::size_t i = 0; i < 4; ++i) x += w[i] * t[i]->f_[n];
      made->f_[n] = x;
    }
    for (std::size_t n = 0; n < made->finf_.size(); ++n) {
      double x = 0;
      for (std::size_t i = 0; i < 4; ++i) x += w[i] * t[i]->finf_[n];
      made->finf_[n] = x;
    }
    made->prepare();
  } else {
    // Outside the shipped indices: the exact solver on the shipped grid (seconds; a progress line).
    RhoTableSpec spec;
    spec.eta = eta;
    made = std::make_unique<RhoTable>(build(spec));
  }
  cache.emplace_back(eta, std::move(made));
  return *cache.back().second;
}

double RhoTable::albedo_from_rho(double rho_value, double optical_thickness) const {
  detail::validate_rho_arguments(0.5, optical_thickness);
  const double hi = rho(1 - std::pow(10.0, u_.front()), optical_thickness);
  require(
      std::isfinite(rho_value) && rho_value > 0 && rho_value <= hi, "rho", rho_value,
      "must be in (0, " + g6(hi) + "], the table's range at optical_thickness = " + g6(optical_thickness));
  // rho decreases with u = log10(1 - albedo): bisection on u.
  double a = u_.front(), b = u_.back();
  for (int it = 0; it < 200 && b - a > 1e-13; ++it) {
    const double m = 0.5 * (a + b);
    const double r = rho(1 - std::pow(10.0, m), optical_thickness);
    (r > rho_value ? a : b) = m;
  }
  return 1 - std::pow(10.0, 0.5 * (a + b));
}

double RhoTable::escape_reflectance(double albedo, double optical_thickness) const {
  return rho(albedo, optical_thickness) * rho_exit_normalization(eta_);
}

}  // namespace appfab::optics
