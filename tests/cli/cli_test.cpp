// The command line's contract: exit codes, --version, --help, --json, errors on stderr.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "run_command.h"

namespace appfab::testing {
namespace {

TEST(Cli, VersionPrintsVersionAndRevision) {
  const auto r = run_command({appfab(), "--version"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("appfab 0.1.0 (git "), std::string::npos) << r.out;
}

TEST(Cli, HelpListsSubcommandsAndExitsZero) {
  const auto r = run_command({appfab(), "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("version"), std::string::npos) << r.out;
}

// Setting up the command line reads no data file: a command that needs none (help, device list,
// as in the virtual USB lab's guest) works where data/ is absent, and one that needs a file fails
// with exit 1 naming it — not with an uncaught exception at start-up.
TEST(Cli, StartsWithoutTheDataFolderAndNamesAMissingDataFile) {
  const std::string env = "APPFAB_DATA_DIR=/nonexistent/appfab-data";
  for (const char* sub : {"fit", "recipe", "bench", "optics", "measure"}) {
    const auto r = run_command({"/usr/bin/env", env, appfab(), sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.err;
  }
  const auto r = run_command(
      {"/usr/bin/env", env, appfab(), "optics", "rho", "--albedo", "0.9", "--optical-thickness", "inf"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("rho_table_eta1.41.json"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << r.err;
}

TEST(Cli, BadOptionIsAUsageErrorOnStderr) {
  const auto r = run_command({appfab(), "--no-such-option"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(Cli, MissingSubcommandIsAUsageError) {
  const auto r = run_command({appfab()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(r.err.empty());
}

TEST(Cli, UnknownSubcommandIsAUsageError) {
  const auto r = run_command({appfab(), "frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

TEST(Cli, VersionJsonIsMachineReadable) {
  const auto r = run_command({appfab(), "version", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc.at("version"), "0.1.0");
  EXPECT_TRUE(doc.contains("git_revision"));
  EXPECT_TRUE(doc.contains("data_dir"));
}

}  // namespace
}  // namespace appfab::testing
