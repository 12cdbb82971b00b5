// The set-up a toolpath carries (post.h): the summary beside it (<toolpath>.json, "appfab.cam_summary")
// and a G-code file's "(appfab-setup ...)" header, read back as written, and refused by name when
// damaged (docs/conventions.md, "Files": "'<file>': <field.path>: <why>").
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "appfab/cam/post.h"
#include "appfab/cam/toolpath.h"
#include "appfab/cam/verify.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "synthetic.h"
#include "temp_dir.h"

namespace appfab::cam {
namespace {

using appfab::testing::error_of;
using appfab::testing::TempDir;

// A roughing + finishing job on a 6 mm mesa (two operations), written as `lang` to `path`.
Plan write_job(const std::string& path, Language lang) {
  const bool rml = lang == Language::kRml1;
  const PlanOptions o =
      testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 10, 4, rml ? 0.01 : 0.001);
  const Plan plan = plan_toolpath(testing::mesa_surface(6, 0.1, 1.0, 2.0, 70, 2),
                                  load_machine(rml ? "roland-egx600" : "generic-gcode"), o);
  write_plan(plan, path, lang);
  return plan;
}

VerifyReport verify(const std::string& path, Language lang) {
  return verify_toolpath(path, load_machine(lang == Language::kRml1 ? "roland-egx600" : "generic-gcode"),
                         {"flat:1", "vbit:30:0.1:2"}, testing::mesa_surface(6, 0.1, 1.0, 2.0, 70, 2));
}

TEST(Summary, ReadsBackTheHeaderSetupAndOperationsWritePlanWrites) {
  const TempDir dir("cam_summary_roundtrip");
  const std::string path = dir / "job.rml";
  const Plan plan = write_job(path, Language::kRml1);
  const nlohmann::json j = read_json_file(path + ".json");
  EXPECT_EQ(j["format"], "appfab.cam_summary");  // the summary has a header (docs/formats.md)
  EXPECT_EQ(j["version"], kCamSummaryVersion);
  const SummaryFile s = read_summary(path + ".json");
  ASSERT_EQ(plan.operations.size(), 2u);
  EXPECT_EQ(s.operations, 2);
  const cam::Setup& w = plan.setup;
  EXPECT_EQ(s.setup.origin, w.origin);
  EXPECT_EQ(s.setup.stock_x0_mm, w.stock_x0_mm);
  EXPECT_EQ(s.setup.stock_y0_mm, w.stock_y0_mm);
  EXPECT_EQ(s.setup.stock.x_mm, w.stock.x_mm);
  EXPECT_EQ(s.setup.stock.y_mm, w.stock.y_mm);
  EXPECT_EQ(s.setup.stock.z_mm, w.stock.z_mm);
  EXPECT_EQ(s.setup.stock.clamp_margin_mm, w.stock.clamp_margin_mm);
  EXPECT_EQ(s.setup.stock.safe_clearance_mm, w.stock.safe_clearance_mm);
  EXPECT_EQ(s.setup.safe_z_mm, w.safe_z_mm);
  EXPECT_EQ(s.setup.offset_x_mm, w.offset_x_mm);
  EXPECT_EQ(s.setup.offset_y_mm, w.offset_y_mm);
  EXPECT_EQ(s.setup.offset_z_mm, w.offset_z_mm);
}

TEST(Summary, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const TempDir dir("cam_summary_reader");
  write_job(dir / "job.rml", Language::kRml1);
  const nlohmann::json good = read_json_file(dir / "job.rml.json");
  appfab::testing::expect_reader_errors({dir / "s.json", good, "appfab.cam_summary", kCamSummaryVersion,
                                         "/setup/offset_mm", "/setup/stock_mm/2"},
                                        [](const std::string& p) { (void)read_summary(p); });
  const std::string file = dir / "s.json";
  const std::string q = "'" + file + "': ";
  nlohmann::json j = good;
  j["setup"]["origin"] = "table";
  appfab::testing::write_json(file, j);
  EXPECT_EQ(error_of([&] { (void)read_summary(file); }),
            q + "setup.origin: 'table': expected model, stock-corner or stock-centre");
  j = good;
  j["setup"]["stock_mm"] = {20, 20};
  appfab::testing::write_json(file, j);
  EXPECT_EQ(error_of([&] { (void)read_summary(file); }),
            q + "setup.stock_mm: must be an array of 3 numbers, got 2");
}

// The verifier reads the summary beside a toolpath whole: a damaged one is an error naming it, for
// RML-1 (whose set-up is there) and for G-code (whose set-up is in its header).
TEST(Summary, VerifyOfAToolpathWithADamagedSummaryNamesIt) {
  for (const Language lang : {Language::kRml1, Language::kGcode}) {
    const TempDir dir("cam_summary_verify");
    const std::string path = dir / (lang == Language::kRml1 ? "job.rml" : "job.nc");
    write_job(path, lang);
    ASSERT_TRUE(verify(path, lang).ok());
    const std::string side = path + ".json";
    const nlohmann::json good = read_json_file(side);
    nlohmann::json j = good;
    j["setup"]["safe_z_model_mm"] = std::numeric_limits<double>::infinity();  // dumped as null
    write_file_atomic(side, j.dump(2));
    EXPECT_EQ(error_of([&] { (void)verify(path, lang); }),
              "'" + side + "': setup.safe_z_model_mm: must be a finite number, got null (NaN or infinity)");
    j = good;
    j.erase("tools");
    write_file_atomic(side, j.dump(2));
    EXPECT_EQ(error_of([&] { (void)verify(path, lang); }), "'" + side + "': tools: missing field");
    write_file_atomic(side, j.dump(2).substr(0, 40));  // cut short
    EXPECT_EQ(appfab::testing::code_of([&] { (void)verify(path, lang); }), ErrorCode::kFormat);
    EXPECT_TRUE(appfab::testing::has(error_of([&] { (void)verify(path, lang); }), "'" + side + "'"));
  }
}

// A G-code file's header carries the set-up field by field; each is named "appfab-setup.<key>".
TEST(Summary, GcodeHeaderSetupNamesTheFieldAtFault) {
  const TempDir dir("cam_setup_header");
  const std::string path = dir / "job.nc";
  write_job(path, Language::kGcode);
  std::filesystem::remove(path + ".json");  // the header alone
  ASSERT_TRUE(verify(path, Language::kGcode).ok());
  const std::string text = read_file(path);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    std::string t = text;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    write_file_atomic(path, t);
  };
  const std::string q = "'" + path + "': appfab-setup.";
  const std::size_t line = text.find("(appfab-setup offset_mm=");
  ASSERT_NE(line, std::string::npos);
  const std::string offset_line = text.substr(line, text.find('\n', line) + 1 - line);
  replaced(offset_line, "");
  EXPECT_EQ(error_of([&] { (void)verify(path, Language::kGcode); }), q + "offset_mm: missing field");
  replaced("(appfab-setup stock_mm=[", "(appfab-setup stock_mm=[null,");
  EXPECT_EQ(error_of([&] { (void)verify(path, Language::kGcode); }),
            q + "stock_mm: must be an array of 3 numbers, got 4");
  replaced(offset_line, "(appfab-setup offset_mm=[0,null,0])\n");
  EXPECT_EQ(error_of([&] { (void)verify(path, Language::kGcode); }),
            q + "offset_mm[1]: must be a finite number, got null (NaN or infinity)");
  replaced(offset_line, "(appfab-setup offset_mm=[0,0,)\n");
  EXPECT_EQ(error_of([&] { (void)verify(path, Language::kGcode); }),
            q + "offset_mm: '[0,0,' is not a JSON value");
}

}  // namespace
}  // namespace appfab::cam
