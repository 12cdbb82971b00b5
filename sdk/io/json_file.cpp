#include "appfab/io/json_file.h"

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

namespace appfab {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error(ErrorCode::kFormat, "'" + path + "': " + why);
}

std::string dotted(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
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

namespace {

// A value as the user wrote it, shortened for a message.
std::string brief(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

}  // namespace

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

void check_json_format(const nlohmann::json& doc, const std::string& path, std::string_view format,
                       int newest_version) {
  if (!doc.is_object()) fail(path, std::string("the document must be a JSON object, got ") + doc.type_name());
  const auto f = doc.find("format");
  if (f == doc.end()) fail(path, "missing field 'format' (expected '" + std::string(format) + "')");
  if (!f->is_string() || f->get<std::string>() != format)
    fail(path, "format is " + brief(*f) + ", expected '" + std::string(format) + "'");
  const auto v = doc.find("version");
  if (v == doc.end()) fail(path, "missing field 'version'");
  if (!v->is_number_integer()) fail(path, "field 'version' must be an integer, got " + brief(*v));
  const auto version = v->get<std::int64_t>();
  if (version < 1) fail(path, "version " + std::to_string(version) + " is not a valid version");
  if (version > newest_version)
    fail(path, "version " + std::to_string(version) + " is newer than this build reads (" +
                   std::to_string(newest_version) + "); update appfab");
}

const nlohmann::json& json_member(const nlohmann::json& obj, const std::string& key, const std::string& path,
                                  const std::string& where) {
  if (!obj.is_object())
    fail(path, (where.empty() ? std::string("the document") : "field '" + where + "'") +
                   " must be an object, got " + obj.type_name());
  const auto it = obj.find(key);
  if (it == obj.end()) fail(path, "missing field '" + dotted(where, key) + "'");
  return *it;
}

std::string json_string(const nlohmann::json& obj, const std::string& key, const std::string& path,
                        const std::string& where) {
  const nlohmann::json& v = json_member(obj, key, path, where);
  if (!v.is_string())
    fail(path, "field '" + dotted(where, key) + "' must be a string, got " + v.type_name() + " " + brief(v));
  return v.get<std::string>();
}

std::string json_string_or(const nlohmann::json& obj, const std::string& key, const std::string& fallback,
                           const std::string& path, const std::string& where) {
  if (obj.is_object() && !obj.contains(key)) return fallback;
  return json_string(obj, key, path, where);
}

}  // namespace appfab
