#include "appfab/lens/design.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/lens/example.h"
#include "error_of.h"
#include "json_reader_cases.h"

namespace appfab::lens {
namespace {

// Random circles under a 100 mm lens; the target is that source shifted by one source pixel along x,
// so the ideal lens is a set of facets all refracting by the same offset.
struct Pair {
  LensSetup setup;
  ImageF source, target;
  Pair() {
    setup.facets = 16;
    setup.microfacets = 3;
    setup.source_width_mm = 125;
    source = random_circles(160, 220, 11);
    target = ImageF(128, 128, 1);
    for (int r = 0; r < 128; ++r)
      for (int c = 0; c < 128; ++c) target.at(c, r) = source.at(c + 16 + 1, r + 16);
  }
};

DesignOptions fast_options() {
  DesignOptions o;
  o.matching.scales = {1.0};
  o.annealing.seed = 3;
  return o;
}

TEST(Design, KnownShiftEndToEnd) {
  Pair p;
  DesignOptions o = fast_options();
  o.anneal = false;
  const DesignResult r = design_lens(p.setup, p.source, p.target, o);
  const double pitch = 125.0 / 160.0;
  int textured = 0;
  for (int f = 0; f < 256; ++f) {
    // Flat tiles (inside one circle) match equally well elsewhere; every textured tile must be
    // matched exactly at the shift.
    // (and so do tiles whose edges all run along x, the direction of the shift).
    double dx2 = 0;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 7; ++x) {
        const double d = r.match.target.at((f % 16) * 8 + x + 1, (f / 16) * 8 + y) -
                         r.match.target.at((f % 16) * 8 + x, (f / 16) * 8 + y);
        dx2 += d * d;
      }
    if (dx2 < 0.2) continue;
    ++textured;
    double xc, yc;
    facet_centre(p.setup, f % 16, f / 16, &xc, &yc);
    EXPECT_NEAR(r.chosen[f].qx_mm, xc + pitch, 1e-3) << f;
    EXPECT_NEAR(r.chosen[f].qy_mm, yc, 1e-3) << f;
  }
  EXPECT_GT(textured, 100);
  EXPECT_GT(r.psnr_db, 24.0);
  EXPECT_GT(r.ssim, 0.85);
  EXPECT_GE(r.surface.min_z(), p.setup.base_thickness_mm - 1e-3);
  EXPECT_LE(r.surface.max_z(), p.setup.max_thickness_mm);
  EXPECT_TRUE(r.heights.converged);
}

TEST(Design, AnnealingSmoothsAndKeepsTheView) {
  Pair p;
  DesignOptions o = fast_options();
  o.matching.accept_mse = 0.02;
  const DesignResult with = design_lens(p.setup, p.source, p.target, o);
  EXPECT_LE(with.energy_after, with.energy_before);
  EXPECT_GT(with.psnr_db, 20.0);
  const DesignResult again = design_lens(p.setup, p.source, p.target, o);
  EXPECT_EQ(with.surface.z_mm, again.surface.z_mm);  // deterministic for the seed
}

TEST(Design, LensJsonRoundTrip) {
  Pair p;
  const DesignResult r = design_lens(p.setup, p.source, p.target, fast_options());
  const auto dir =
      std::filesystem::temp_directory_path() / ("appfab_lens_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_lens_files(dir.string(), p.setup, r.chosen, r.surface, &r);
  EXPECT_TRUE(std::filesystem::exists(dir / "heightmap.exr"));
  // The CAM height map agrees with the exact surface at its sample points inside the lenslets.
  const HeightMap hm = read_heightmap((dir / "heightmap.exr").string());
  EXPECT_EQ(hm.nx, r.surface.samples);
  EXPECT_NEAR(hm.at(hm.nx / 2, hm.ny / 3), r.surface.height_at(hm.x_mm(hm.nx / 2), hm.y_mm(hm.ny / 3)), 1e-4);
  const LensFile lf = read_lens_json((dir / "lens.json").string());
  EXPECT_EQ(lf.setup.facets, 16);
  EXPECT_EQ(lf.surface.z_mm, r.surface.z_mm);
  ASSERT_EQ(lf.chosen.size(), r.chosen.size());
  EXPECT_EQ(lf.chosen[7].qx_mm, r.chosen[7].qx_mm);
  // The simulator working from the file reproduces the design's view.
  SimulateOptions so;
  so.width_px = so.height_px = 128;
  EXPECT_EQ(simulate_view(lf.surface, p.source, so).view.data, r.view.data);
  // Corrupt and future files are refused by name.
  write_file_atomic((dir / "bad.json").string(), "{\"format\": \"appfab.lens\", \"version\": 9}");
  try {
    read_lens_json((dir / "bad.json").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  // The reader's messages name the file and the field (appfab/io/json_fields.h).
  const std::string json_path = (dir / "lens.json").string();
  const nlohmann::json good = nlohmann::json::parse(read_file(json_path));
  appfab::testing::expect_reader_errors({json_path, good, "appfab.lens", 2, "/setup/ior", "/fpts/rows/5/2"},
                                        [](const std::string& path) { read_lens_json(path); });
  // Version 2 holds the views and the channels; a version 1 file (no eye offset, no views) still
  // reads, as the one view of an eye above the lens centre.
  EXPECT_EQ(good["version"], 2);
  ASSERT_EQ(lf.views.size(), 1u);
  EXPECT_EQ(lf.views[0].eye_mm, p.setup.eye_mm);
  EXPECT_EQ(lf.channels, 1);
  nlohmann::json v1 = good;
  v1["version"] = 1;
  v1.erase("views");
  v1.erase("channels");
  v1["setup"].erase("eye_dx_mm");
  v1["setup"].erase("eye_dy_mm");
  appfab::testing::write_json(json_path, v1);
  const LensFile old = read_lens_json(json_path);
  ASSERT_EQ(old.views.size(), 1u);
  EXPECT_EQ(old.views[0].eye_dx_mm, 0.0);
  EXPECT_EQ(old.views[0].eye_mm, p.setup.eye_mm);
  EXPECT_EQ(old.surface.z_mm, r.surface.z_mm);
  for (const auto& [field, value, says] : std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
           {"rotation_deg", 45, "views[0].rotation_deg: 45: must be 0, 90, 180 or 270"},
           {"eye_mm", 30, "views[0]: eye_mm = 30: must be above the lens"},
           {"source", -1, "views[0].source: "}}) {
    nlohmann::json bad = good;
    bad["views"][0][field] = value;
    appfab::testing::write_json(json_path, bad);
    const std::string e = appfab::testing::error_of([&] { read_lens_json(json_path); });
    EXPECT_NE(e.find(says), std::string::npos) << e;
  }
  nlohmann::json j = good;
  j["setup"]["ior"] = 0.5;
  appfab::testing::write_json(json_path, j);
  EXPECT_EQ(
      appfab::testing::error_of([&] { read_lens_json(json_path); }).rfind("'" + json_path + "': setup: ", 0),
      0u);
  std::filesystem::remove_all(dir);
}

// A lens.json with the right header but without its "setup" or "fpts" object, or with them of the
// wrong type: appfab::Error naming the file and the field, never nlohmann's out_of_range.
TEST(Design, LensJsonWithoutSetupNamesTheField) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("appfab_lens_nosetup_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "lens.json").string();
  for (const auto& [doc, says] : std::vector<std::pair<std::string, std::string>>{
           {R"({"format": "appfab.lens", "version": 1})", "setup: missing field"},
           {R"({"format": "appfab.lens", "version": 1, "setup": 5})",
            "setup: must be an object, got number 5"},
           {R"({"format": "appfab.lens", "version": 1, "setup": {"lens_mm": 100}})",
            "setup.facets: missing field"},
       }) {
    write_file_atomic(path, doc);
    try {
      read_lens_json(path);
      ADD_FAILURE() << doc;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kFormat);
      EXPECT_NE(std::string(e.what()).find("'" + path + "': " + says), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "raw library error: " << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Design, BadSetupNamesTheField) {
  Pair p;
  p.setup.max_thickness_mm = 10;  // below the base
  try {
    design_lens(p.setup, p.source, p.target, fast_options());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_thickness_mm"), std::string::npos);
  }
}

TEST(Renders, HeatmapCountsOverlaps) {
  LensSetup s;
  s.facets = 2;
  std::vector<Fpt> chosen(4, Fpt{50.0f, 50.0f, 1.0f, 0.0f});  // all four facets use the same patch
  int mx = 0;
  const ImageF h = patch_heatmap(s, 100, 100, chosen, &mx);
  EXPECT_EQ(mx, 4);
  EXPECT_FLOAT_EQ(h.data[3 * (50 * 100 + 50)], 1.0f);    // red at the shared patch
  EXPECT_FLOAT_EQ(h.data[3 * (2 * 100 + 2) + 2], 1.0f);  // blue far away (0 overlaps)
  LensSurface surf(s, 20.0f);
  const ImageF img = render_shaded(surf, 16);
  EXPECT_EQ(img.width, 16);
}

}  // namespace
}  // namespace appfab::lens
