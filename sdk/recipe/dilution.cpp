// Hierarchical dilution plan, spec §3.8 (see dilution.h for the rules and error model).
#include "appfab/recipe/dilution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab::recipe {
namespace {

std::string level_id(const std::string& pigment, int level) {
  return level == 0 ? "master:" + pigment : pigment + "@" + std::to_string(level);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct FinalUse {
  std::string pigment;
  int level;
  double g;
};

}  // namespace

void DilutionOptions::validate() const {
  const std::string at_most = " and at most " + fmt("%g", kMaxWeightG) + " g (a bench plan)";
  require(std::isfinite(sample_g) && sample_g > 0 && sample_g <= kMaxWeightG, "sample_g", sample_g,
          "must be > 0" + at_most);
  require(master_fraction > 0 && master_fraction <= 1, "master_fraction", master_fraction,
          "must be in (0, 1]");
  require(std::isfinite(master_batch_g) && master_batch_g > 0 && master_batch_g <= kMaxWeightG,
          "master_batch_g", master_batch_g, "must be > 0" + at_most);
  require(std::isfinite(min_weighing_g) && min_weighing_g > 0 && min_weighing_g <= kMaxWeightG,
          "min_weighing_g", min_weighing_g, "must be > 0" + at_most);
  require(std::isfinite(balance_g) && balance_g >= 0 && balance_g < min_weighing_g, "balance_g", balance_g,
          "must be in [0, min_weighing_g)");
  require(std::isfinite(catalyst_ratio) && catalyst_ratio > 0 && catalyst_ratio <= 1e6, "catalyst_ratio",
          catalyst_ratio, "must be in (0, 1e6]");
  require(drop_fraction >= 0 && drop_fraction < 1, "drop_fraction", drop_fraction, "must be in [0, 1)");
  require(sample_g * catalyst_ratio / (catalyst_ratio + 1) >= 2 * min_weighing_g, "sample_g", sample_g,
          "too small: the mix must hold at least two minimum weighings");
}

DilutionPlan plan_dilutions(const std::vector<Recipe>& recipes, const DilutionOptions& o) {
  o.validate();
  require(!recipes.empty(), "plan_dilutions: no recipes given");
  DilutionPlan plan;
  plan.options = o;
  const double mix_g = o.sample_g * o.catalyst_ratio / (o.catalyst_ratio + 1.0);
  const double catalyst_g = o.sample_g - mix_g;
  const double d = o.balance_g;

  // 1. Per recipe: which level of each pigment, and how many grams of it, the final mix takes.
  std::vector<std::vector<FinalUse>> uses(recipes.size());
  std::map<std::string, std::map<int, double>> need;  // pigment -> level -> grams for final mixes
  for (std::size_t r = 0; r < recipes.size(); ++r) {
    const Recipe& rec = recipes[r];
    rec.validate();
    const std::string rname =
        rec.name.empty() ? "recipe " + std::to_string(r + 1) : "recipe '" + rec.name + "'";
    std::vector<std::pair<std::string, double>> active;  // pigment, fraction of the pre-catalyst mix
    for (const auto& [p, c] : rec.concentrations) {
      if (c <= 0) continue;
      if (c < o.drop_fraction) {
        plan.dropped.emplace_back(rec.name, p);
        continue;
      }
      const double cm = c * o.sample_g / mix_g;
      if (cm > o.master_fraction)
        throw Error(ErrorCode::kInvalidArgument,
                    rname + ": pigment '" + p + "' = " + fmt("%.6g", c) + " needs " + fmt("%.6g", cm) +
                        " of the pre-catalyst mix, more than the master batch's " +
                        fmt("%.6g", o.master_fraction));
      active.emplace_back(p, cm);
    }
    const double n = static_cast<double>(active.size());
    std::vector<FinalUse> u;
    double total = 0.0;
    for (const auto& [p, cm] : active) {
      int k = 0;
      while (o.master_fraction / std::pow(2.0, k + 1) >= 2.0 * n * cm && k < kMaxDilutionLevels) ++k;
      const double g = cm * mix_g / (o.master_fraction / std::pow(2.0, k));
      u.push_back({p, k, g});
      total += g;
    }
    // Weighings under the minimum: use a more dilute level while the base keeps its minimum.
    for (auto& x : u) {
      while (x.g < o.min_weighing_g && total + x.g <= mix_g - o.min_weighing_g &&
             x.level < kMaxDilutionLevels) {
        total += x.g;
        x.g *= 2;
        ++x.level;
      }
      if (x.g < o.min_weighing_g)
        throw Error(ErrorCode::kInvalidArgument,
                    rname + ": pigment '" + x.pigment + "' needs " + fmt("%.4g", x.g) +
                        " g, under min_weighing_g = " + fmt("%g", o.min_weighing_g) +
                        " g, and the mix has no room for a more dilute level; "
                        "raise sample_g");
    }
    const double base_g = mix_g - total;
    if (base_g < -1e-9 || (base_g > 1e-9 && base_g < o.min_weighing_g))
      throw Error(ErrorCode::kInvalidArgument, rname + ": the pigment dilutions leave " +
                                                   fmt("%.4g", base_g) +
                                                   " g of base, under min_weighing_g; raise sample_g");
    for (const auto& x : u) need[x.pigment][x.level] += x.g;
    uses[r] = std::move(u);
  }

  // 2. Per pigment, bottom-up: level k is made from Q_k/2 of level k-1 and Q_k/2 of base.
  std::map<std::string, std::map<int, double>> error_of;  // pigment -> level -> relative error
  for (const auto& [p, levels] : need) {
    const int deepest = levels.rbegin()->first;
    std::vector<double> q(deepest + 1, 0.0);
    for (int k = deepest; k >= 1; --k) {
      const auto it = levels.find(k);
      q[k] = (it != levels.end() ? it->second : 0.0) + (k < deepest ? q[k + 1] / 2.0 : 0.0);
      q[k] = std::max(q[k], 2.0 * o.min_weighing_g);
    }
    const auto it0 = levels.find(0);
    const double master_g = (it0 != levels.end() ? it0->second : 0.0) + (deepest >= 1 ? q[1] / 2.0 : 0.0);
    if (master_g > o.master_batch_g)
      throw Error(ErrorCode::kInvalidArgument,
                  "pigment '" + p + "': the plan needs " + fmt("%.1f", master_g) +
                      " g of master batch, more than master_batch_g = " + fmt("%g", o.master_batch_g));
    plan.master_use_g[p] = master_g;
    double e = 0.0;  // the master batch is taken as exact; its own weighing error adds on top
    error_of[p][0] = 0.0;
    for (int k = 1; k <= deepest; ++k) {
      const double a = q[k] / 2.0, b = q[k] / 2.0;
      e += d / a * b / (a + b) + d / (a + b);
      error_of[p][k] = e;
      DilutionStep s;
      s.kind = DilutionStep::Kind::kHalving;
      s.id = level_id(p, k);
      s.pigment = p;
      s.level = k;
      s.concentration = o.master_fraction / std::pow(2.0, k);
      s.inputs = {{level_id(p, k - 1), a}, {"base", b}};
      s.output_g = a + b;
      s.relative_error = e;
      plan.steps.push_back(std::move(s));
    }
  }

  // 3. Final mixes: dilutions, base, then the catalyst last.
  for (std::size_t r = 0; r < recipes.size(); ++r) {
    DilutionStep s;
    s.kind = DilutionStep::Kind::kFinal;
    s.id = "final:" + (recipes[r].name.empty() ? std::to_string(r + 1) : recipes[r].name);
    double total = 0.0;
    for (const auto& x : uses[r]) {
      s.inputs.push_back({level_id(x.pigment, x.level), x.g});
      total += x.g;
    }
    const double base_g = std::max(0.0, mix_g - total);
    if (base_g > 0) s.inputs.push_back({"base", base_g});
    s.inputs.push_back({"catalyst", catalyst_g});
    s.output_g = o.sample_g;
    const double weighings = static_cast<double>(s.inputs.size());
    for (const auto& x : uses[r]) {
      const double conc = o.master_fraction / std::pow(2.0, x.level);
      s.achieved[x.pigment] = conc * x.g / o.sample_g;
      s.relative_errors[x.pigment] = error_of[x.pigment][x.level] + d / x.g + d * weighings / o.sample_g;
    }
    plan.steps.push_back(std::move(s));
  }
  return plan;
}

std::string DilutionPlan::to_text() const {
  std::ostringstream os;
  const auto& o = options;
  const double mix_g = o.sample_g * o.catalyst_ratio / (o.catalyst_ratio + 1.0);
  os << "Dilution plan (spec §3.8): samples of " << fmt("%.2f", o.sample_g) << " g = " << fmt("%.2f", mix_g)
     << " g mix + " << fmt("%.2f", o.sample_g - mix_g) << " g catalyst (1:" << fmt("%g", o.catalyst_ratio)
     << "); balance ±" << fmt("%.2f", o.balance_g) << " g; at least " << fmt("%g", o.min_weighing_g)
     << " g per weighing\n";
  os << "Master batches (" << fmt("%g", o.master_fraction * 100) << " % pigment in base, "
     << fmt("%g", o.master_batch_g) << " g each) used:\n";
  for (const auto& [p, g] : master_use_g) os << "  " << p << ": " << fmt("%.2f", g) << " g\n";
  int n = 0;
  for (const auto& s : steps) {
    os << fmt("%3.0f", ++n) << ". ";
    if (s.kind == DilutionStep::Kind::kHalving) {
      os << "make " << s.id << " (" << fmt("%.6g", s.concentration * 100) << " %): ";
    } else {
      os << s.id << ": ";
    }
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
      if (s.kind == DilutionStep::Kind::kFinal && s.inputs[i].what == "catalyst")
        os << "; mix, then add ";
      else if (i > 0)
        os << " + ";
      os << fmt("%.2f", s.inputs[i].g) << " g " << s.inputs[i].what;
    }
    os << " -> " << fmt("%.2f", s.output_g) << " g";
    if (s.kind == DilutionStep::Kind::kHalving) {
      os << "  (concentration ±" << fmt("%.2f", s.relative_error * 100) << " %)\n";
    } else {
      os << "\n";
      for (const auto& [p, c] : s.achieved)
        os << "       " << p << ": " << fmt("%.6g", c * 100) << " % of the sample (±"
           << fmt("%.2f", s.relative_errors.at(p) * 100) << " %)\n";
    }
  }
  for (const auto& [r, p] : dropped)
    os << "dropped: " << (r.empty() ? "(unnamed)" : r) << " " << p << " (below " << fmt("%g", o.drop_fraction)
       << " of the sample)\n";
  return os.str();
}

void to_json(nlohmann::json& j, const DilutionPlan& plan) {
  using nlohmann::json;
  const auto& o = plan.options;
  j = {{"format", "appfab.dilution_plan"},
       {"version", kDilutionPlanFormatVersion},
       {"options",
        {{"sample_g", o.sample_g},
         {"master_fraction", o.master_fraction},
         {"master_batch_g", o.master_batch_g},
         {"min_weighing_g", o.min_weighing_g},
         {"balance_g", o.balance_g},
         {"catalyst_ratio", o.catalyst_ratio},
         {"drop_fraction", o.drop_fraction}}},
       {"master_use_g", plan.master_use_g},
       {"steps", json::array()},
       {"dropped", json::array()}};
  for (const auto& s : plan.steps) {
    json js = {{"id", s.id},
               {"kind", s.kind == DilutionStep::Kind::kHalving ? "halving" : "final"},
               {"output_g", s.output_g},
               {"inputs", json::array()}};
    for (const auto& w : s.inputs) js["inputs"].push_back({{"what", w.what}, {"g", w.g}});
    if (s.kind == DilutionStep::Kind::kHalving) {
      js["pigment"] = s.pigment;
      js["level"] = s.level;
      js["concentration"] = s.concentration;
      js["relative_error"] = s.relative_error;
    } else {
      js["achieved"] = s.achieved;
      js["relative_errors"] = s.relative_errors;
    }
    j["steps"].push_back(std::move(js));
  }
  for (const auto& [r, p] : plan.dropped) j["dropped"].push_back({{"recipe", r}, {"pigment", p}});
}

}  // namespace appfab::recipe
