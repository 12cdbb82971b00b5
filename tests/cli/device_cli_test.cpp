// `appfab device ...` end to end against the virtual instrument: JSON keys, offline program check,
// dry run, and a run whose event log equals the dry-run edge list.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_command.h"

namespace appfab::testing {
namespace {

using nlohmann::json;

std::string example() { return std::string(APPFAB_TEST_DATA_DIR) + "/examples/programs/hdr_10bands.json"; }

std::string temp_file(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << content;
  return path;
}

TEST(DeviceCli, InfoJsonHasTheDocumentedKeys) {
  const auto r = run_command({appfab(), "device", "info", "--device", "sim", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("protocol_version"), 1);
  EXPECT_EQ(j.at("firmware_version"), "0.1.0");
  EXPECT_EQ(j.at("board"), "sim");
}

TEST(DeviceCli, ProgramCheckAcceptsTheExampleAndNamesTheFault) {
  auto r = run_command({appfab(), "device", "program", "--check", example(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("valid"), true);
  EXPECT_EQ(j.at("edges"), 80);
  // 10 000 lead-in + 10 × (20 000 + 1000+4000+16000 + 2×1000) + 9 × 40 000 µs.
  EXPECT_EQ(j.at("duration_us"), 10000 + 10 * 43000 + 9 * 40000);

  std::ifstream in(example());
  json doc = json::parse(in);
  doc["steps"][3]["channel"] = 9;
  const std::string bad = temp_file("bad_channel.json", doc.dump());
  r = run_command({appfab(), "device", "program", "--check", bad});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("steps[3].channel = 9: unknown_channel"), std::string::npos) << r.err;
}

TEST(DeviceCli, RunEventsEqualTheDryRunEdges) {
  auto r = run_command({appfab(), "device", "dry-run", "--program", example(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json dry = json::parse(r.out);
  ASSERT_EQ(dry.at("edges").size(), 80u);
  const std::string events = ::testing::TempDir() + "/events.jsonl";
  r = run_command({appfab(), "-q", "device", "run", "--program", example(), "--events", events, "--sim-speed",
                   "20", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).at("exposures"), 30);
  std::ifstream in(events);
  std::string line;
  std::vector<json> ev;
  uint64_t start = 0;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    if (j["type"] == "exposure") ev.push_back(j);
    if (j["type"] == "run_done") {
      EXPECT_EQ(j["status"], "ok");
      start = j["start_tick"];
    }
  }
  ASSERT_EQ(ev.size(), 30u);
  ASSERT_GT(start, 0u);
  size_t matched = 0;
  for (const auto& e : ev) {
    EXPECT_LT(e["trigger_start_host_ns"].get<int64_t>(), e["trigger_end_host_ns"].get<int64_t>());
    for (const auto& edge : dry["edges"]) {
      if (edge["step"] != e["step"] || edge["exposure"] != e["exposure"]) continue;
      if (edge["kind"] == "trigger_start") {
        EXPECT_EQ(e["trigger_start_tick"].get<uint64_t>(), start + edge["tick"].get<uint64_t>());
        ++matched;
      }
      if (edge["kind"] == "trigger_end") {
        EXPECT_EQ(e["trigger_end_tick"].get<uint64_t>(), start + edge["tick"].get<uint64_t>());
        ++matched;
      }
    }
  }
  EXPECT_EQ(matched, 60u);
}

TEST(DeviceCli, DryRunPlotsTheTimingDiagram) {
  const std::string svg = ::testing::TempDir() + "/timing.svg";
  const auto r = run_command({appfab(), "device", "dry-run", "--program", example(), "--plot", svg});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(svg);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("LED reflectance 0"), std::string::npos);
  EXPECT_NE(text.find("LED profile 4"), std::string::npos);
  EXPECT_NE(text.find("trigger / frame window"), std::string::npos);
}

TEST(DeviceCli, UnknownDeviceSchemeIsAClearError) {
  const auto r = run_command({appfab(), "device", "info", "--device", "tcp:1.2.3.4"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown scheme 'tcp'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace appfab::testing
