#include "appfab/io/json_file.h"

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"

namespace appfab {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error(ErrorCode::kFormat, "'" + path + "': " + why);
}

// nlohmann's messages start "[json.exception.parse_error.101] "; the user needs what follows.
std::string without_prefix(const std::string& what) {
  if (what.rfind("[json.exception.", 0) == 0) {
    const auto end = what.find("] ");
    if (end != std::string::npos) return what.substr(end + 2);
  }
  return what;
}

}  // namespace

// One pass over the bytes, tracking strings (and their escapes) so brackets inside strings do not
// count.
void check_json_depth(std::string_view text, const std::string& path) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        fail(path, "JSON nests deeper than the limit of " + std::to_string(kMaxJsonDepth) +
                       " arrays/objects (at byte " + std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

nlohmann::json parse_json(std::string_view text, const std::string& path) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos)
    fail(path, "empty file, expected a JSON document");
  check_json_depth(text, path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(path, "not valid JSON: " + without_prefix(e.what()));
  }
}

nlohmann::json read_json_file(const std::string& path, std::uint64_t max_bytes) {
  return parse_json(read_file(path, max_bytes), path);
}

// The accessors below are json_fields.h under their older names, so their messages read the same.
void check_json_format(const nlohmann::json& doc, const std::string& path, std::string_view format,
                       int newest_version) {
  check_header(doc, path, format, newest_version);
}

const nlohmann::json& json_member(const nlohmann::json& obj, const std::string& key, const std::string& path,
                                  const std::string& where) {
  return JsonField(obj, path, where)[key].json();
}

std::string json_string(const nlohmann::json& obj, const std::string& key, const std::string& path,
                        const std::string& where) {
  return JsonField(obj, path, where)[key].text();
}

std::string json_string_or(const nlohmann::json& obj, const std::string& key, const std::string& fallback,
                           const std::string& path, const std::string& where) {
  return JsonField(obj, path, where).text_or(key, fallback);
}

}  // namespace appfab
