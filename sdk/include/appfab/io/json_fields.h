// JSON fields: checked access to the fields of a parsed appfab document (docs/formats.md), one set
// of helpers every reader uses, so every message reads "'<file>': <field.path>: <why>".
//
// Contract
//   json_field_error(file, field, why): throws Error(kFormat) "'<file>': <field>: <why>"; the
//     "'<file>': " part is left out when file is "" (a document parsed from memory), the "<field>: "
//     part when field is "" (the document as a whole).
//   check_header(doc, file, format, newest_version): the document is an object whose "format" is the
//     string `format` ("appfab.<type>") and whose "version" is an integer in [1, newest_version];
//     returns the version. Messages: "'F': format: missing field", "'F': format: 'appfab.x' is not
//     'appfab.lens'", "'F': version: 2 is newer than this build reads (1); update appfab",
//     "'F': version: 0 is not a valid version", "'F': version: must be an integer, got 1.5".
//   check_header(field, format, newest_version): the same for a document embedded in another at
//     field.path() (a session's "plan": "'F': plan.format: ...").
//   JsonField: a value of the document together with its file name and its field path ("" for the
//     document, "profile.fibres[2].row_px" inside it). The value and the file name are referred to,
//     not copied: both must outlive the JsonField (temporaries are refused at compile time).
//     - object() / array(): the value itself, or "'F': path: must be an object, got array".
//     - f["key"]: the member, or "'F': path.key: missing field"; f[i]: the element i of an array,
//       or "'F': path: has 3 elements, needs at least 5". has(key) / find(key): optional members
//       (a member that is present and null counts as present; readers decide what null means).
//     - number(): a finite number. JSON has no NaN or infinity: nlohmann writes them as null, so a
//       null number is reported as "must be a finite number, got null (NaN or infinity)".
//     - integer(lo, hi): an integer (not 2.5, not 2.0) in [lo, hi], else "must be an integer, got
//       2.5" or "7: must be in [0, 4]"; int32() is integer over the range of int.
//     - text(), boolean(), numbers() (an array of finite numbers, element paths "path[i]"),
//       numbers(n) (exactly n of them), texts().
//     - number_or / text_or / boolean_or(key, fallback): the member when present, else fallback.
//     All errors are Error(kFormat).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace appfab {

[[noreturn]] void json_field_error(const std::string& file, const std::string& field, const std::string& why);

int check_header(const nlohmann::json& doc, const std::string& file, std::string_view format,
                 int newest_version);

class JsonField;
int check_header(const JsonField& doc, std::string_view format, int newest_version);

class JsonField {
 public:
  // The document `doc` read from `file` (field path "").
  JsonField(const nlohmann::json& doc, const std::string& file) : v_(&doc), file_(&file) {}
  // A value at `path` inside a document read from `file`.
  JsonField(const nlohmann::json& value, const std::string& file, std::string path)
      : v_(&value), file_(&file), path_(std::move(path)) {}
  JsonField(const nlohmann::json&&, const std::string&) = delete;
  JsonField(const nlohmann::json&, const std::string&&) = delete;
  JsonField(const nlohmann::json&&, const std::string&, std::string) = delete;
  JsonField(const nlohmann::json&, const std::string&&, std::string) = delete;

  const nlohmann::json& json() const { return *v_; }
  const std::string& file() const { return *file_; }
  const std::string& path() const { return path_; }
  bool is_null() const { return v_->is_null(); }

  [[noreturn]] void fail(const std::string& why) const;

  const JsonField& object() const;
  const JsonField& array() const;
  std::size_t size() const;  // of an array

  bool has(const std::string& key) const;
  std::optional<JsonField> find(const std::string& key) const;
  JsonField operator[](const std::string& key) const;
  JsonField operator[](const char* key) const { return (*this)[std::string(key)]; }
  JsonField operator[](std::size_t i) const;
  JsonField operator[](int i) const { return (*this)[static_cast<std::size_t>(i < 0 ? -1 : i)]; }

  double number() const;
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const;
  int int32() const {
    return static_cast<int>(integer(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  std::string text() const;
  bool boolean() const;
  std::vector<double> numbers() const;
  std::vector<double> numbers(std::size_t count) const;
  std::vector<std::string> texts() const;

  double number_or(const std::string& key, double fallback) const;
  std::string text_or(const std::string& key, const std::string& fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;

 private:
  const nlohmann::json* v_;
  const std::string* file_;
  std::string path_;
};

}  // namespace appfab
