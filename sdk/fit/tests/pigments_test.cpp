#include "appfab/fit/pigments.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "appfab/core/error.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::fit {
namespace {

TEST(Pigments, MixIsLinearInConcentrations) {
  const PigmentSet s = table_a3_pigments();
  // 0.1 % white + 0.001 % red + base: σs(blue) = 1e-3·1100 + 1e-5·2 + (1 − 1.01e-3)·1e-4.
  const auto c = s.concentration_vector({{"white", 1e-3}, {"red", 1e-5}});
  EXPECT_DOUBLE_EQ(c[s.base_index()], 1.0 - 1.01e-3);
  const MixedParameters m = s.mix(c, 0);
  EXPECT_NEAR(m.sigma_s_per_mm, 1.1 + 2e-5 + (1 - 1.01e-3) * 1e-4, 1e-15);
  EXPECT_NEAR(m.sigma_a_per_mm, 1e-6 + 5e-3 + (1 - 1.01e-3) * 1e-3, 1e-15);
  EXPECT_NEAR(m.albedo(), m.sigma_s_per_mm / (m.sigma_s_per_mm + m.sigma_a_per_mm), 1e-15);
  // Red band: red's σs = 170 dominates its colour.
  EXPECT_NEAR(s.mix(c, 2).sigma_s_per_mm, 0.8 + 1.7e-3, 1e-12);
}

TEST(Pigments, JsonRoundTripAndValidation) {
  const auto path =
      std::filesystem::temp_directory_path() / ("appfab_pigments_" + std::to_string(::getpid()) + ".json");
  PigmentSet s = table_a3_pigments();
  write_pigments(path.string(), s);
  const PigmentSet r = read_pigments(path.string());
  EXPECT_EQ(r.components, s.components);
  EXPECT_EQ(r.sigma_a_per_mm, s.sigma_a_per_mm);
  EXPECT_EQ(r.band_centres_nm, s.band_centres_nm);
  s.sigma_a_per_mm[1][2] = -1;
  EXPECT_THROW(write_pigments(path.string(), s), Error);
  EXPECT_EQ(read_pigments(path.string()).sigma_a_per_mm[1][2], 0.0);  // old file intact
  s = table_a3_pigments();
  s.sigma_s_per_mm[0].pop_back();
  EXPECT_THROW(s.validate(), Error);
  EXPECT_THROW(table_a3_pigments().index("purple"), Error);
  std::filesystem::remove(path);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h).
TEST(Pigments, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  nlohmann::json good;
  to_json(good, table_a3_pigments());
  const appfab::testing::TempDir dir("pigments_reader");
  appfab::testing::expect_reader_errors({dir / "pigments.json", good, "appfab.pigments",
                                         kPigmentsFormatVersion, "/sigma_a_per_mm", "/sigma_s_per_mm/2/1"},
                                        [](const std::string& p) { read_pigments(p); });
  nlohmann::json j = good;
  j["sigma_a_per_mm"][4].push_back(1.0);
  appfab::testing::write_json(dir / "pigments.json", j);
  EXPECT_EQ(appfab::testing::error_of([&] { read_pigments(dir / "pigments.json"); }),
            "'" + (dir / "pigments.json") + "': sigma_a_per_mm[4]: must be an array of 3 numbers, got 4");
}

}  // namespace
}  // namespace appfab::fit
