// `appfab optics ...` end to end: JSON fields, known values, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace appfab::testing {
namespace {

nlohmann::json run_json(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {appfab(), "-q"};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = run_command(argv);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(OpticsCli, McReproducesVanDeHulstSlab) {
  const auto doc =
      run_json({"optics", "mc", "--albedo", "0.9", "--g", "0.75", "--eta", "1", "--optical-thickness", "2",
                "--photons", "200000", "--seed", "5", "--threads", "2", "--json"});
  const double se = doc.at("diffuse_reflectance_stderr").get<double>();
  EXPECT_NEAR(doc.at("diffuse_reflectance").get<double>(), 0.09739, 3 * se);
  EXPECT_EQ(doc.at("specular_reflectance").get<double>(), 0.0);
  EXPECT_GT(doc.at("photons_per_second").get<double>(), 0.0);
  EXPECT_TRUE(doc.contains("transmittance"));
}

TEST(OpticsCli, RhoAndProfileMatchTheLibrary) {
  const auto rho =
      run_json({"optics", "rho", "--albedo", "0.99", "--optical-thickness", "inf", "--exact", "--json"});
  EXPECT_NEAR(rho.at("rho").get<double>() / rho.at("rho_exact").get<double>() - 1, 0, 3e-4);
  const auto p = run_json({"optics", "profile", "--albedo", "0.99", "--sigma-t-per-mm", "1", "--thickness-mm",
                           "inf", "--r-mm", "1,2,5", "--json"});
  ASSERT_EQ(p.at("R").size(), 3u);
  EXPECT_GT(p.at("R")[0].get<double>(), p.at("R")[1].get<double>());
  EXPECT_GT(p.at("R")[2].get<double>(), 0.0);
}

TEST(OpticsCli, TableBuildWritesALoadableTable) {
  const std::string path = (std::filesystem::temp_directory_path() / "appfab_cli_rho.json").string();
  const auto r = run_command({appfab(), "-q", "optics", "table", "build", "--eta", "1.33", "--u-step", "0.5",
                              "--v-step", "0.5", "--quadrature-points", "8", "--out", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = run_json({"optics", "rho", "--albedo", "0.9", "--optical-thickness", "1", "--eta", "1.33",
                             "--table", path, "--exact", "--json"});
  EXPECT_NEAR(doc.at("rho").get<double>() / doc.at("rho_exact").get<double>() - 1, 0, 0.02);
  std::filesystem::remove(path);
}

TEST(OpticsCli, BadValuesAreErrorsNamingTheParameter) {
  auto r = run_command({appfab(), "optics", "rho", "--albedo", "1.5", "--optical-thickness", "1", "--json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("albedo"), std::string::npos) << r.err;
  r = run_command(
      {appfab(), "optics", "profile", "--albedo", "0.9", "--sigma-t-per-mm", "1", "--r-mm", "1,x"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("r-mm"), std::string::npos) << r.err;
  // Any index in [1, 3] has a table (RhoTable::for_eta); one outside is an error naming eta.
  r = run_command({appfab(), "optics", "rho", "--albedo", "0.9", "--optical-thickness", "1", "--eta", "0.5"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("eta"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace appfab::testing
