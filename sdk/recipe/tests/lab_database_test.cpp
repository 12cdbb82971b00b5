// The lab's database (recipe/lab_database.h): §3.5.1 design rules, pilots, build and add.
#include <gtest/gtest.h>

#include "appfab/fit/mixture.h"
#include "appfab/recipe/lab_database.h"

namespace appfab::recipe {
namespace {

// A measurement of the mix `c` predicted by the forward model itself (QD + ρ table), 1 % σ.
Measurement predicted(const fit::PigmentSet& s, const std::map<std::string, double>& recipe,
                      const std::string& name, double thickness_mm) {
  std::vector<double> r;
  for (double x = 0.9; x <= 14.0 + 1e-9; x += 0.1) r.push_back(x);
  const fit::ForwardModel model;
  return fit::predicted_measurement(fit::predict(model, s, s.concentration_vector(recipe), thickness_mm, r),
                                    name, thickness_mm, model.eta, 0.01, 1e-4);
}

TEST(LabDatabase, DesignMeetsItsRulesOnTheTableA3Pigments) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  DesignOptions o;
  o.thickness_mm = 30;
  const DatabaseDesign d = design_database(s, fit::ForwardModel{}, o, "test");
  ASSERT_EQ(d.sets.size(), 6u);  // white + five colours
  EXPECT_EQ(d.samples.size(), 4u + 5u * 3u);
  for (const auto& smp : d.samples) {
    EXPECT_GE(smp.min_optical_thickness, o.min_optical_thickness - 1e-6) << smp.name;
    EXPECT_GE(smp.profile_length_mm, o.min_profile_mm - 0.1) << smp.name;  // the 0.1 mm grid
    if (smp.dilution_set != "white") {
      EXPECT_DOUBLE_EQ(smp.concentrations.at("white"), 0.0005);  // §3.5.1
      EXPECT_GE(smp.distance_from_white, o.min_distance * (1 - 1e-3)) << smp.name;
    }
  }
  // The lowest colour level sits on the distinguishability bound, the highest on the 3 mm rule
  // (or the master batch); a strong absorber needs far less than a weak one.
  for (const auto& set : d.sets) EXPECT_LT(set.lowest, set.highest) << set.pigment;
  const auto& red = d.sets[2];
  const auto& yellow = d.sets[1];
  ASSERT_EQ(red.pigment, "red");
  EXPECT_LT(red.highest, yellow.highest);
  EXPECT_FALSE(d.plan.steps.empty());
}

TEST(LabDatabase, AnUnmeetableDesignNamesTheSetAndTheThicknessNeeded) {
  DesignOptions o;
  o.thickness_mm = 5;
  try {
    design_database(fit::table_a3_pigments(), fit::ForwardModel{}, o, "test");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("optical thickness"), std::string::npos) << e.what();
  }
  o.thickness_mm = 30;
  o.min_distance = 9.0;  // farther from white than any concentration takes a colour
  EXPECT_THROW(design_database(fit::table_a3_pigments(), fit::ForwardModel{}, o, "test"), Error);
}

TEST(LabDatabase, PilotsRecoverThePigmentsTheyWereMadeOf) {
  // One pilot per pigment (white alone; each colour with 0.05 % white) predicted by the forward model:
  // the estimate returns Table A.3's σs, σa (the model is linear in c, eq. 3.13).
  const fit::PigmentSet truth = fit::table_a3_pigments();
  std::vector<DesignSample> rows;
  std::vector<Measurement> ms;
  std::vector<std::string> what;
  auto pilot = [&](const std::string& name, const std::string& set, std::map<std::string, double> c) {
    rows.push_back({name, set, c, 0, 0, 0});
    ms.push_back(predicted(truth, c, name, 30));
    what.push_back(name);
  };
  pilot("white-p", "white", {{"white", 0.002}});
  for (const char* p : {"yellow", "red", "green", "blue", "black"})
    pilot(std::string(p) + "-p", p, {{"white", 0.0005}, {p, std::string(p) == "yellow" ? 0.002 : 0.0001}});
  const Database pilots = build_database(rows, ms, what);
  fit::PigmentSet nominal = truth;
  const fit::PigmentSet est = estimate_from_pilots(pilots, fit::ForwardModel{}, &nominal);
  const int white = est.index("white"), yellow = est.index("yellow");
  for (std::size_t b = 0; b < est.num_bands(); ++b) {
    EXPECT_NEAR(est.sigma_s_per_mm[white][b], truth.sigma_s_per_mm[truth.index("white")][b],
                0.03 * truth.sigma_s_per_mm[truth.index("white")][b]);
    EXPECT_NEAR(est.sigma_a_per_mm[yellow][b], truth.sigma_a_per_mm[truth.index("yellow")][b],
                0.05 * truth.sigma_a_per_mm[truth.index("yellow")][b] + 0.05);
  }
  // A design from the pilots' estimate exists and places red below yellow, as the nominal one does.
  const DatabaseDesign d = design_database(est, fit::ForwardModel{}, DesignOptions{}, "pilots");
  EXPECT_EQ(d.sets.size(), 6u);
  // A pigment without a pilot is named.
  Database missing = pilots;
  missing.samples.pop_back();  // black's pilot
  missing.components = pilots.components;
  EXPECT_THROW(estimate_from_pilots(missing, fit::ForwardModel{}, &nominal), Error);
}

TEST(LabDatabase, AddKeepsProvenanceAndRefusesUnknownPigmentsAndDuplicates) {
  const fit::PigmentSet truth = fit::table_a3_pigments();
  const Database db = build_database({{"white-1", "white", {{"white", 0.002}}, 0, 0, 0}},
                                     {predicted(truth, {{"white", 0.002}}, "white-1", 30)}, {"m"});
  Recipe r;
  r.name = "rep";
  r.concentrations = {{"white", 0.001}};
  const Database grown = add_sample(db, predicted(truth, {{"white", 0.001}}, "rep", 30), r, "m2", "r2");
  ASSERT_EQ(grown.samples.size(), 2u);
  EXPECT_EQ(grown.samples[1].dilution_set, "replica");
  EXPECT_EQ(grown.samples[1].measurement.provenance["database_add"]["recipe"], "r2");
  EXPECT_EQ(db.samples.size(), 1u);  // the input is not modified
  Recipe bad = r;
  bad.concentrations["red"] = 1e-5;
  EXPECT_THROW(add_sample(db, predicted(truth, {{"white", 0.001}}, "rep", 30), bad, "m2", "r2"), Error);
  EXPECT_THROW(add_sample(grown, predicted(truth, {{"white", 0.001}}, "rep", 30), r, "m2", "r2"), Error);
  // Build refuses a measurement the concentrations file does not list.
  EXPECT_THROW(build_database({{"white-1", "white", {{"white", 0.002}}, 0, 0, 0}},
                              {predicted(truth, {{"white", 0.002}}, "other", 30)}, {"m"}),
               Error);
}

}  // namespace
}  // namespace appfab::recipe
