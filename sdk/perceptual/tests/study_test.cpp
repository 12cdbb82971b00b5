// The perceptual study end to end on a small Monte Carlo run (known truth: Table A.3 pigments).
#include "appfab/perceptual/study.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "appfab/core/progress.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/png.h"

namespace appfab::perceptual {
namespace {

TEST(PerceptualStudy, PerceptualRecipesAreNotAboveTheSection354OnesAndTheReportIsWritten) {
  Progress::set_global_enabled(false);
  StudyOptions o;
  o.synth.photons = 10000;  // enough for the §3.5.2 fitting range (docs/fit.md) in every band; 5000 is not
  o.perceptual.samples = 24;
  o.synth.threads = 1;
  o.targets = 2;
  const StudyResult r = run_study(fit::table_a3_pigments(), o);
  ASSERT_EQ(r.targets.size(), 2u);
  EXPECT_EQ(r.illuminants, (std::vector<std::string>{"D65", "A", "planck:4700"}));
  for (const auto& t : r.targets) {
    EXPECT_LE(t.perceptual.predicted.total, t.global.predicted.total) << t.name;
    EXPECT_GT(t.global.predicted.total, 0.0) << t.name;
    EXPECT_EQ(t.global.rho_delta_e00.size(), 3u);
    EXPECT_EQ(t.perceptual.replica_rho.size(), 3u);
    for (const auto& [ill, de] : t.perceptual.rho_delta_e00) EXPECT_GE(de, 0.0) << ill;
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("appfab_perceptual_study_" + std::to_string(::getpid()));
  write_study_report(r, o, dir.string(), "test");
  const std::string md = read_file((dir / "perceptual.md").string());
  EXPECT_NE(md.find("| perceptual (F̃) |"), std::string::npos);
  EXPECT_NE(md.find("on 2 of 2 targets"), std::string::npos) << md;
  const ImageF png = read_png((dir / "perceptual_swatches.png").string());
  EXPECT_EQ(png.width, 3 * 64 + 4 * 8);
  EXPECT_EQ(png.height, 2 * (48 + 8) + 8);
  std::filesystem::remove_all(dir);
}

TEST(PerceptualStudy, BadOptionsNameTheField) {
  StudyOptions o;
  o.perceptual.illuminant = "planck:-1";
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.perceptual.translucency_weight = -2;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.targets = 0;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace appfab::perceptual
