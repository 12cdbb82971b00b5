// Test support: the four ways every appfab JSON reader refuses a file (docs/conventions.md, "Files"),
// each with the message "'<file>': <field.path>: <why>" of appfab/io/json_fields.h.
//
// expect_reader_errors(c, read) writes c.good to c.path and expects `read(c.path)` to accept it,
// then writes four broken copies and expects exactly these messages:
//   a wrong format      "'P': format: 'appfab.not_<type>' is not '<format>'"
//   a newer version     "'P': version: <newest+1> is newer than this build reads (<newest>); update appfab"
//   a missing field     "'P': <missing>: missing field"                (c.missing, a JSON pointer)
//   a NaN               "'P': <not_finite>: must be a finite number, got null (NaN or infinity)"
//                       (nlohmann writes NaN as null; c.not_finite, a JSON pointer; c.nan_why
//                       for an integer field)
// JSON pointers ("/profile/fibres/0/row_px") are named in messages as field paths
// ("profile.fibres[0].row_px").
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "error_of.h"

namespace appfab::testing {

struct ReaderCase {
  std::string path;        // where the reader's file is written
  nlohmann::json good;     // a document the reader accepts
  std::string format;      // "appfab.<type>"
  int newest_version = 1;  // the newest version the reader reads
  std::string missing;     // JSON pointer of a required field
  std::string not_finite;  // JSON pointer of a number field
  // What a NaN there is (an integer field says "must be an integer, got null").
  std::string nan_why = "must be a finite number, got null (NaN or infinity)";
};

// "/a/0/b" -> "a[0].b"
inline std::string field_path_of(const std::string& pointer) {
  std::string out;
  std::size_t i = 1;
  while (i <= pointer.size()) {
    const std::size_t j = std::min(pointer.find('/', i), pointer.size());
    const std::string token = pointer.substr(i, j - i);
    if (!token.empty() && token.find_first_not_of("0123456789") == std::string::npos)
      out += "[" + token + "]";
    else
      out += (out.empty() ? "" : ".") + token;
    i = j + 1;
  }
  return out;
}

inline void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream(path, std::ios::binary) << j.dump(1) << "\n";
}

inline void expect_reader_errors(const ReaderCase& c, const std::function<void(const std::string&)>& read) {
  const std::string q = "'" + c.path + "': ";
  write_json(c.path, c.good);
  EXPECT_EQ(error_of([&] { read(c.path); }), "") << "the good document must read";

  nlohmann::json j = c.good;
  j["format"] = "appfab.not_" + c.format.substr(c.format.find('.') + 1);
  write_json(c.path, j);
  EXPECT_EQ(error_of([&] { read(c.path); }),
            q + "format: '" + j["format"].get<std::string>() + "' is not '" + c.format + "'");

  j = c.good;
  j["version"] = c.newest_version + 1;
  write_json(c.path, j);
  EXPECT_EQ(error_of([&] { read(c.path); }), q + "version: " + std::to_string(c.newest_version + 1) +
                                                 " is newer than this build reads (" +
                                                 std::to_string(c.newest_version) + "); update appfab");

  if (c.missing.empty() || c.not_finite.empty()) {
    // A reader that takes no required field besides the header (or no number) has only the header
    // cases; say so in the test.
    ADD_FAILURE() << "expect_reader_errors needs a required field and a number field";
    return;
  }
  j = c.good;
  const nlohmann::json::json_pointer missing(c.missing);
  ASSERT_TRUE(j.contains(missing)) << c.missing;
  j[missing.parent_pointer()].erase(missing.back());
  write_json(c.path, j);
  EXPECT_EQ(error_of([&] { read(c.path); }), q + field_path_of(c.missing) + ": missing field");

  j = c.good;
  const nlohmann::json::json_pointer nan(c.not_finite);
  ASSERT_TRUE(j.contains(nan) && j[nan].is_number()) << c.not_finite;
  j[nan] = std::numeric_limits<double>::quiet_NaN();  // dumped as null
  write_json(c.path, j);
  EXPECT_EQ(error_of([&] { read(c.path); }), q + field_path_of(c.not_finite) + ": " + c.nan_why);
}

}  // namespace appfab::testing
