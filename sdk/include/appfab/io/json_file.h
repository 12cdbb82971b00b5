// JSON files: the one parse path every appfab JSON reader goes through, with the input limits of
// input_limits.h, and checked access for the fields readers take.
//
// Contract
//   read_json_file(path, max_bytes) reads `path` with read_file (a regular file of at most max_bytes,
//   kMaxJsonFileBytes by default) and parses it with parse_json.
//   parse_json(text, path) parses a document whose arrays/objects nest at most kMaxJsonDepth deep;
//   the depth is counted over the text before any DOM is built, so a 100,000-deep document is
//   refused without recursion. Errors, all Error(kFormat) and naming `path`: an empty document,
//   nesting deeper than the limit (with the byte offset), and nlohmann's syntax errors (line and
//   column, without the library's "[json.exception...]" prefix).
//   check_json_format / json_member / json_string / json_string_or: the older names of check_header
//   and JsonField's access (appfab/io/json_fields.h), with the same messages ("'P': setup.ior:
//   missing field"); `where` is the dotted location of `obj` in the document ("" for the top
//   level). New readers use json_fields.h.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "appfab/io/input_limits.h"

namespace appfab {

// "appfab.lens" (docs/formats.md): written by geometry/lens, read by lens and cam alike.
inline constexpr int kLensFormatVersion = 2;  // 2: eye offset, views, channels (docs/formats.md)

nlohmann::json parse_json(std::string_view text, const std::string& path);
// The depth check of parse_json alone, for text parsed elsewhere (G-code set-up comments).
void check_json_depth(std::string_view text, const std::string& path);
nlohmann::json read_json_file(const std::string& path, std::uint64_t max_bytes = kMaxJsonFileBytes);

void check_json_format(const nlohmann::json& doc, const std::string& path, std::string_view format,
                       int newest_version);

const nlohmann::json& json_member(const nlohmann::json& obj, const std::string& key, const std::string& path,
                                  const std::string& where = "");
std::string json_string(const nlohmann::json& obj, const std::string& key, const std::string& path,
                        const std::string& where = "");
std::string json_string_or(const nlohmann::json& obj, const std::string& key, const std::string& fallback,
                           const std::string& path, const std::string& where = "");

}  // namespace appfab
