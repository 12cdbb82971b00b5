#include "appfab/core/error.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>

#include "appfab/core/paths.h"
#include "appfab/core/version.h"

namespace appfab {
namespace {

TEST(Error, CarriesCodeAndMessage) {
  try {
    throw Error(ErrorCode::kFormat, "bad.json: missing 'format'");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFormat);
    EXPECT_STREQ(e.what(), "bad.json: missing 'format'");
    EXPECT_EQ(error_code_name(e.code()), "format");
  }
}

TEST(Error, RequireNamesParameterAndValue) {
  EXPECT_NO_THROW(require(true, "thickness_mm", 2.0, "must be > 0"));
  try {
    require(false, "thickness_mm", -2.5, "must be > 0");
    FAIL() << "require(false) did not throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(std::string(e.what()), "thickness_mm = -2.5: must be > 0");
  }
}

// NaN compares false with everything: a check such as !(v < 0) or v != 0 says "ok" for it. The
// value itself decides: NaN never passes, and the message says nan.
TEST(Error, RequireNeverPassesNan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  try {
    require(!(nan < 0), "gouge_tol_mm", nan, "must be >= 0");
    FAIL() << "require let NaN through";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(std::string(e.what()), "gouge_tol_mm = nan: must be >= 0");
  }
  EXPECT_THROW(require(true, "rho_weight", -nan, "must be > 0"), Error);
  EXPECT_NO_THROW(require(true, "thickness_mm", std::numeric_limits<double>::infinity(), "may be inf"));
}

// std::filesystem threw its own exception (printed by the CLI as an internal error) for a folder
// under /proc or below an existing file.
TEST(Paths, MakeDirectoriesNamesTheOptionAndTheReason) {
  const std::string base = ::testing::TempDir() + "/appfab_make_dirs_" + std::to_string(::getpid());
  std::filesystem::remove_all(base);
  EXPECT_NO_THROW(make_directories(base + "/a/b", "--out"));
  EXPECT_TRUE(std::filesystem::is_directory(base + "/a/b"));
  EXPECT_NO_THROW(make_directories(base + "/a/b", "--out"));  // exists: nothing to do
  std::ofstream(base + "/file") << "x";
  for (const std::string& bad : {base + "/file/x", base + "/file", std::string("/proc/appfab_no_such/x")}) {
    try {
      make_directories(bad, "--out");
      ADD_FAILURE() << bad << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kIo);
      EXPECT_EQ(std::string(e.what()).rfind("--out = '" + bad + "': cannot create the folder: ", 0), 0u)
          << e.what();
    }
  }
  std::filesystem::remove_all(base);
}

TEST(Error, EveryCodeHasADistinctName) {
  const ErrorCode codes[] = {ErrorCode::kInvalidArgument, ErrorCode::kIo,        ErrorCode::kFormat,
                             ErrorCode::kNotFound,        ErrorCode::kDevice,    ErrorCode::kProtocol,
                             ErrorCode::kTimeout,         ErrorCode::kNumerical, ErrorCode::kUnsupported,
                             ErrorCode::kInternal};
  std::set<std::string_view> names;
  for (auto c : codes) names.insert(error_code_name(c));
  EXPECT_EQ(names.size(), std::size(codes));
}

TEST(Version, IsTheProjectVersion) {
  EXPECT_STREQ(version(), "0.1.0");
  EXPECT_GT(std::string(git_revision()).size(), 0u);
}

}  // namespace
}  // namespace appfab
