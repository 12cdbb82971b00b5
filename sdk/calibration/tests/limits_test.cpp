// A virtual sample's Monte Carlo photon count has the optics' stated maximum (optics/mc.h).
#include <gtest/gtest.h>

#include "appfab/calibration/virtual_instrument.h"
#include "appfab/core/error.h"
#include "appfab/optics/mc.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::calibration {
namespace {

using appfab::testing::error_of;

nlohmann::json sample_json() {
  VirtualSample s;
  s.model = "mc";
  s.bands.push_back({450, 0.99, 4.0, -1});
  return to_json(s);
}

// mc_photons of 1e15 was accepted (weeks of Monte Carlo); -5 and 1e30 were cast to uint64 unchecked.
TEST(VirtualSampleLimits, PhotonCountsAreWholeNumbersUpToTheMaximum) {
  for (double n : {1e15, 1e30, -5.0, 999.0, 5000.5}) {
    auto j = sample_json();
    j["mc_photons"] = n;
    const std::string msg = error_of([&] { virtual_sample_from_json(j, "S.json"); });
    EXPECT_NE(msg.find("mc_photons"), std::string::npos) << n << ": " << msg;
    EXPECT_NE(msg.find("[1000, 1e10]"), std::string::npos) << n << ": " << msg;
  }
  auto j = sample_json();
  j["mc_photons"] = 1e10;
  EXPECT_EQ(virtual_sample_from_json(j, "S.json").mc_photons, 10000000000ULL);  // optics::kMaxMcPhotons
  j["mc_seed"] = -1;
  EXPECT_NE(error_of([&] { virtual_sample_from_json(j, "S.json"); }).find("mc_seed"), std::string::npos);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h).
TEST(VirtualSampleReader, NamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const appfab::testing::TempDir dir("virtual_sample_reader");
  appfab::testing::expect_reader_errors({dir / "sample.json", sample_json(), "appfab.virtual_sample", 1,
                                         "/bands/0/sigma_t_per_mm", "/bands/0/albedo"},
                                        [](const std::string& p) { read_virtual_sample(p); });
  auto j = sample_json();
  j["bands"][0]["albedo"] = 1.5;
  EXPECT_EQ(error_of([&] { virtual_sample_from_json(j, "S.json"); }),
            "'S.json': bands[0].albedo: 1.5: must be in (0, 1)");
}

}  // namespace
}  // namespace appfab::calibration
