#include "appfab/io/measurement.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab {
namespace {

using nlohmann::json;

std::filesystem::path temp_dir(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("appfab_meas_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

Measurement sample_measurement() {
  Measurement m;
  m.sample = "white-0.05";
  m.thickness_mm = 30.0;
  m.eta = 1.41;
  for (double c : {465.0, 530.0, 630.0}) {
    BandMeasurement b;
    b.centre_nm = c;
    b.rho = 0.5 + c / 10000.0;
    b.rho_sigma = 0.001;
    for (int i = 0; i < 5; ++i) {
      b.r_mm.push_back(1.0 + i);
      b.profile.push_back(std::exp(-0.5 * i) / (1.0 + i));
      b.profile_sigma.push_back(0.01);
    }
    m.bands.push_back(b);
  }
  m.bands[1].fit_range_mm = std::array<double, 2>{1.5, 4.0};
  m.provenance = {{"synthetic", {{"seed", 7}}}};
  return m;
}

using appfab::testing::error_of;

TEST(Measurement, RoundTripsThroughAFileExactly) {
  const auto dir = temp_dir("rt");
  const std::string path = (dir / "m.json").string();
  const Measurement m = sample_measurement();
  write_measurement(path, m);
  const Measurement r = read_measurement(path);
  EXPECT_EQ(r.sample, m.sample);
  EXPECT_DOUBLE_EQ(r.thickness_mm, 30.0);
  ASSERT_EQ(r.bands.size(), 3u);
  EXPECT_EQ(r.band_centres_nm(), (std::vector<double>{465, 530, 630}));
  EXPECT_EQ(r.bands[2].profile, m.bands[2].profile);
  EXPECT_EQ(r.bands[0].rho, m.bands[0].rho);
  ASSERT_TRUE(r.bands[1].fit_range_mm.has_value());
  EXPECT_EQ((*r.bands[1].fit_range_mm)[1], 4.0);
  EXPECT_FALSE(r.bands[0].fit_range_mm.has_value());
  EXPECT_EQ(r.provenance["synthetic"]["seed"], 7);
  std::filesystem::remove_all(dir);
}

TEST(Measurement, SemiInfiniteThicknessIsWrittenAsNull) {
  Measurement m = sample_measurement();
  m.thickness_mm = std::numeric_limits<double>::infinity();
  json j;
  to_json(j, m);
  EXPECT_TRUE(j["thickness_mm"].is_null());
  Measurement r;
  from_json(j, r);
  EXPECT_TRUE(std::isinf(r.thickness_mm));
}

TEST(Measurement, FibreDiameterIsOptionalAndChecked) {
  Measurement m = sample_measurement();
  json j;
  to_json(j, m);
  EXPECT_FALSE(j.contains("fibre_diameter_mm"));  // a pencil beam, as files written before the field
  Measurement r;
  from_json(j, r);
  EXPECT_EQ(r.fibre_diameter_mm, 0.0);
  m.fibre_diameter_mm = 1.0;
  to_json(j, m);
  EXPECT_EQ(j["fibre_diameter_mm"], 1.0);
  from_json(j, r);
  EXPECT_EQ(r.fibre_diameter_mm, 1.0);
  j["fibre_diameter_mm"] = -1.0;
  EXPECT_NE(error_of([&] { from_json(j, r); }).find("fibre_diameter_mm"), std::string::npos);
  j["fibre_diameter_mm"] = "wide";
  EXPECT_NE(error_of([&] { from_json(j, r); }).find("fibre_diameter_mm"), std::string::npos);
}

TEST(Measurement, RejectsBadFieldsNamingThem) {
  json j;
  to_json(j, sample_measurement());
  {
    json k = j;
    k["bands"][2]["profile"]["sigma"].erase(0);
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("bands[2].profile.sigma"),
              std::string::npos);
  }
  {
    json k = j;
    k["bands"][0]["rho"] = nullptr;  // how NaN would arrive
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("bands[0].rho"),
              std::string::npos);
  }
  {
    json k = j;
    k["version"] = 2;
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("newer"),
              std::string::npos);
  }
  {
    json k = j;
    k["format"] = "appfab.recipe";
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("format"),
              std::string::npos);
  }
  {
    json k = j;
    k["bands"][1]["profile"]["r_mm"][3] = 0.5;
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("increasing"),
              std::string::npos);
  }
  {
    json k = j;
    k.erase("bands");
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("bands"),
              std::string::npos);
  }
  {
    json k = j;
    k["thickness_mm"] = -2;
    EXPECT_NE(error_of([&] {
                Measurement m;
                from_json(k, m);
              }).find("thickness_mm"),
              std::string::npos);
  }
}

TEST(Measurement, ReaderNamesTheFileAndWriterKeepsTheOldFileOnInvalidInput) {
  const auto dir = temp_dir("bad");
  const std::string path = (dir / "m.json").string();
  write_file_atomic(path, "{\"format\": \"appfab.measurement\", \"version\": 1, \"thickness_mm\": NaN}");
  const std::string msg = error_of([&] { read_measurement(path); });
  EXPECT_NE(msg.find(path), std::string::npos);
  write_measurement(path, sample_measurement());
  Measurement bad = sample_measurement();
  bad.bands[0].rho = std::nan("");
  EXPECT_THROW(write_measurement(path, bad), Error);
  EXPECT_EQ(read_measurement(path).bands[0].rho, sample_measurement().bands[0].rho);
  std::filesystem::remove_all(dir);
}

Database sample_database() {
  Database db;
  db.components = {"white", "red", "base"};
  DatabaseSample a;
  a.name = "w1";
  a.dilution_set = "white";
  a.concentrations = {{"white", 0.001}};
  a.measurement = sample_measurement();
  DatabaseSample b = a;
  b.name = "r1";
  b.dilution_set = "red";
  b.concentrations = {{"white", 0.0005}, {"red", 0.0002}};
  db.samples = {a, b};
  return db;
}

TEST(Database, ConcentrationMatrixFillsTheBase) {
  const auto c = sample_database().concentration_matrix();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0][0], 0.001);
  EXPECT_DOUBLE_EQ(c[0][1], 0.0);
  EXPECT_DOUBLE_EQ(c[0][2], 0.999);
  EXPECT_DOUBLE_EQ(c[1][2], 1.0 - 0.0007);
}

TEST(Database, RoundTripsAndResolvesMeasurementFiles) {
  const auto dir = temp_dir("db");
  const Database db = sample_database();
  write_database((dir / "db.json").string(), db);
  const Database r = read_database((dir / "db.json").string());
  EXPECT_EQ(r.components, db.components);
  EXPECT_EQ(r.samples[1].dilution_set, "red");
  EXPECT_EQ(r.samples[1].concentrations.at("red"), 0.0002);

  std::filesystem::create_directories(dir / "m");
  write_measurement((dir / "m" / "x.json").string(), sample_measurement());
  json j = {{"format", "appfab.database"},
            {"version", 1},
            {"components", {"white", "base"}},
            {"samples", {{{"concentrations", {{"white", 0.01}}}, {"measurement_file", "m/x.json"}}}}};
  write_file_atomic((dir / "ref.json").string(), j.dump());
  const Database s = read_database((dir / "ref.json").string());
  EXPECT_EQ(s.samples[0].name, "white-0.05");
  EXPECT_EQ(s.samples[0].measurement.bands.size(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(Database, RejectsUnknownComponentsAndBadConcentrations) {
  Database db = sample_database();
  db.samples[1].concentrations["blue"] = 0.1;
  EXPECT_NE(error_of([&] { db.validate(); }).find("samples[1].concentrations.blue"), std::string::npos);
  db = sample_database();
  db.samples[0].concentrations["white"] = 1.5;
  EXPECT_NE(error_of([&] { db.validate(); }).find("samples[0].concentrations.white"), std::string::npos);
  db = sample_database();
  db.samples[1].measurement.bands.pop_back();
  EXPECT_NE(error_of([&] { db.validate(); }).find("samples[1].measurement.bands"), std::string::npos);
  db = sample_database();
  db.base = "silicone";
  EXPECT_NE(error_of([&] { db.validate(); }).find("base"), std::string::npos);
}

// The readers' messages name the file and the field (appfab/io/json_fields.h).
TEST(Measurement, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const testing::TempDir dir("measurement_reader");
  json good;
  to_json(good, sample_measurement());
  testing::expect_reader_errors({dir / "m.json", good, "appfab.measurement", kMeasurementFormatVersion,
                                 "/bands/1/centre_nm", "/bands/2/profile/sigma/3"},
                                [](const std::string& p) { read_measurement(p); });
  json j = good;
  j["bands"][0]["rho"] = 2.5;
  write_file_atomic(dir / "m.json", j.dump());
  EXPECT_EQ(error_of([&] { read_measurement(dir / "m.json"); }),
            "'" + (dir / "m.json") + "': bands[0].rho: 2.5: must be in [0, 2)");
}

TEST(Database, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const testing::TempDir dir("database_reader");
  json good;
  to_json(good, sample_database());
  testing::expect_reader_errors({dir / "db.json", good, "appfab.database", kDatabaseFormatVersion,
                                 "/samples/1/concentrations", "/samples/0/measurement/bands/0/rho"},
                                [](const std::string& p) { read_database(p); });
  json j = good;
  j["samples"][1]["concentrations"]["red"] = 1.5;
  write_file_atomic(dir / "db.json", j.dump());
  EXPECT_EQ(error_of([&] { read_database(dir / "db.json"); }),
            "'" + (dir / "db.json") + "': samples[1].concentrations.red: 1.5: must be in [0, 1]");
}

}  // namespace
}  // namespace appfab
