// Fixed blocks of work (core/blocks.h): results in block order whatever the thread count, each block
// run once, errors passed on, bit-exact packing of doubles.
#include "appfab/core/blocks.h"

#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "appfab/core/error.h"

namespace appfab {
namespace {

TEST(Blocks, ResultsInBlockOrderOnceEachForAnyThreadCount) {
  for (const int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> calls(50);
    const auto results = local_executor().run(
        50, threads,
        [&](std::size_t i) {
          ++calls[i];
          return std::to_string(i * i);
        },
        nullptr);
    ASSERT_EQ(results.size(), 50u) << threads;
    for (std::size_t i = 0; i < 50; ++i) {
      EXPECT_EQ(results[i], std::to_string(i * i)) << "threads " << threads;
      EXPECT_EQ(calls[i].load(), 1) << "block " << i << " threads " << threads;
    }
  }
  EXPECT_TRUE(local_executor()
                  .run(
                      0, 2, [](std::size_t) { return std::string("x"); }, nullptr)
                  .empty());
}

TEST(Blocks, ABlockErrorIsThrownWithItsCodeAndMessage) {
  try {
    local_executor().run(
        10, 2,
        [](std::size_t i) -> std::string {
          if (i == 7) throw Error(ErrorCode::kNumerical, "block 7: did not converge");
          return "ok";
        },
        nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNumerical);
    EXPECT_STREQ(e.what(), "block 7: did not converge");
  }
}

TEST(Blocks, OnLeadRunsHereAndPassesItsResultAndErrors) {
  EXPECT_EQ(local_executor().on_lead([] { return std::string("written"); }), "written");
  EXPECT_THROW(
      local_executor().on_lead([]() -> std::string { throw Error(ErrorCode::kIo, "'x': cannot write"); }),
      Error);
  EXPECT_TRUE(local_executor().is_lead());
  EXPECT_EQ(local_executor().ranks(), 1);
}

TEST(Blocks, PackedDoublesKeepEveryBit) {
  const std::vector<double> v = {0.1,
                                 -0.0,
                                 1e-310,
                                 std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN(),
                                 6.02214076e23};
  const std::vector<double> back = unpack_doubles(pack_doubles(v));
  ASSERT_EQ(back.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[i]), std::bit_cast<std::uint64_t>(v[i])) << i;
  EXPECT_TRUE(unpack_doubles("").empty());
  try {
    unpack_doubles(std::string(12, 'a'));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInternal);
    EXPECT_NE(std::string(e.what()).find("12 bytes"), std::string::npos) << e.what();
  }
}

TEST(Blocks, TheProcessExecutorIsTheLocalOneUnlessSet) {
  EXPECT_EQ(&process_executor(), &local_executor());
  const LocalExecutor other;
  set_process_executor(&other);
  EXPECT_EQ(&process_executor(), &other);
  set_process_executor(nullptr);
  EXPECT_EQ(&process_executor(), &local_executor());
}

}  // namespace
}  // namespace appfab
