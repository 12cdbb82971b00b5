#include "appfab/editor/history.h"

#include <gtest/gtest.h>

#include "appfab/core/error.h"

namespace appfab::editor {
namespace {

HistoryEntry entry(const std::string& label, double white) {
  HistoryEntry e;
  e.label = label;
  e.recipe.concentrations = {{"white", white}};
  return e;
}

TEST(History, UndoRedoAndTheRedoBranch) {
  History h;
  EXPECT_THROW(h.current(), Error);
  EXPECT_FALSE(h.can_undo());
  h.push(entry("start", 0.01));
  h.push(entry("+L", 0.02));
  h.push(entry("+T", 0.03));
  EXPECT_EQ(h.current().label, "+T");
  EXPECT_EQ(h.undo().label, "+L");
  EXPECT_EQ(h.undo().label, "start");
  EXPECT_FALSE(h.can_undo());
  EXPECT_THROW(h.undo(), Error);
  EXPECT_EQ(h.redo().label, "+L");
  EXPECT_TRUE(h.can_redo());
  h.push(entry("-a", 0.04));  // drops "+T"
  EXPECT_FALSE(h.can_redo());
  EXPECT_THROW(h.redo(), Error);
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h.undo().recipe.concentrations.at("white"), 0.02);
  const nlohmann::json j = to_json(h);
  EXPECT_EQ(j["index"], 1);
  EXPECT_EQ(j["entries"][2]["label"], "-a");
  EXPECT_TRUE(j["entries"][0]["delta_e00_to_target"].is_null());
}

TEST(History, CapacityDropsTheOldest) {
  History h(2);
  h.push(entry("a", 0.01));
  h.push(entry("b", 0.01));
  h.push(entry("c", 0.01));
  EXPECT_EQ(h.size(), 2u);
  EXPECT_EQ(h.undo().label, "b");
  EXPECT_FALSE(h.can_undo());
}

}  // namespace
}  // namespace appfab::editor
