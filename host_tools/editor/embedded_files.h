// The page's static files (web/), embedded in the program at build time by cmake/embed_files.cmake.
//
// Contract
//   kEmbeddedFiles[0 .. kEmbeddedFileCount) are the files of web/ by their path relative to it
//   ("index.html", "editor.js"); `bytes` holds `size` bytes (plus a terminating 0 that is not
//   counted). find_embedded_file(path) returns the file or nullptr; content_type_of(path) is the
//   MIME type by extension (text/html, text/javascript, text/css, image/svg+xml; else
//   application/octet-stream), with "; charset=utf-8" for text.
#pragma once

#include <cstddef>
#include <string_view>

namespace appfab::editor_server {

struct EmbeddedFile {
  const char* path;
  const unsigned char* bytes;
  std::size_t size;
};

extern const EmbeddedFile kEmbeddedFiles[];
extern const std::size_t kEmbeddedFileCount;

const EmbeddedFile* find_embedded_file(std::string_view path);
std::string_view content_type_of(std::string_view path);

}  // namespace appfab::editor_server
