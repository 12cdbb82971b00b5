#include "appfab/io/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "appfab/core/error.h"

namespace appfab {
namespace {

TEST(AtomicFile, WritesAndReplacesLeavingNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / ("appfab_atomic_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.json").string();
  write_file_atomic(path, "first");
  write_file_atomic(path, "second");
  EXPECT_EQ(read_file(path), "second");
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FailureNamesThePathAndKeepsTheOldFile) {
  try {
    write_file_atomic("/nonexistent-dir/x.json", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.json"), std::string::npos);
  }
  EXPECT_THROW(read_file("/nonexistent-dir/x.json"), Error);
}

// A full disk (the test budget): the file that crosses it is not committed and leaves nothing
// behind; an append that crosses it is cut back to the old length; with space again both work.
TEST(AtomicFile, FullDiskLeavesNoHalfFileAndNoTornAppend) {
  const auto dir = std::filesystem::temp_directory_path() / ("appfab_full_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "a.json").string(), log = (dir / "log.jsonl").string();
  write_file_atomic(path, "old");
  append_file_durable(log, "{\"n\": 1}\n");
  set_disk_budget_for_testing(12);
  try {
    write_file_atomic(path, std::string(40, 'x'));
    ADD_FAILURE() << "40 bytes fitted into 12";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(path), "old");
  EXPECT_THROW(append_file_durable(log, "{\"n\": 2, \"long\": \"xxxxxxxxxxxxxxxx\"}\n"), Error);
  EXPECT_EQ(read_file(log), "{\"n\": 1}\n");
  set_disk_budget_for_testing(std::nullopt);
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) (void)e, ++entries;
  EXPECT_EQ(entries, 2);  // no temporary left
  write_file_atomic(path, "new");
  append_file_durable(log, "{\"n\": 3}\n");
  EXPECT_EQ(read_file(path), "new");
  EXPECT_EQ(read_file(log), "{\"n\": 1}\n{\"n\": 3}\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace appfab
