// The appearance editor's web server (spec §3.7.2–3.7.3, Fig. 3.7; docs/editor.md "Page" and
// "API"): one page and a small JSON API over HTTP/1.1 (cpp-httplib), in front of a Backend that
// holds the editing session.
//
// Contract
//   ServerOptions: listen_address is an IPv4/IPv6 literal or host name to bind (127.0.0.1 by default:
//   the editor has no authentication, so other interfaces are opt-in and the CLI warns about them);
//   port 0..65535, 0 = a free port chosen by the system. max_body_bytes (1 ..
//   kMaxRequestBodyBytesLimit) bounds a request body: a Content-Length over it is refused with 413
//   from the headers, before the body is read, and a body without a Content-Length (chunked) with
//   411. validate() throws Error(kInvalidArgument) naming the field.
//   Server(backend, options, log): bind() binds the socket and returns the port (Error(kIo) naming
//   the address and port when the system refuses); run() serves until stop() (blocking; every
//   request on a pool of worker threads; the backend is called under one mutex, so it need not be
//   thread-safe); stop() may be called from any thread, also before run(). url() is
//   "http://<address>:<port>/" once bound.
//   Routes (docs/editor.md "API"): GET / and the embedded static files (index.html, editor.js,
//   editor.css); GET /api/state; POST /api/choose, /api/step, /api/undo, /api/redo, /api/recipe,
//   /api/export; GET /api/image/<name>.png; GET /api/download/<name>. Every reply to /api is JSON
//   except images and downloads. A failed request is a 4xx (5xx for a failure of the server itself)
//   with a JSON body {"error": "<message>", "code": "<appfab error code>"}, and the server keeps
//   serving: malformed JSON or a body that is not an object 400; a field of the wrong type or out of
//   range 400; an unknown pigment or variation 400; an unavailable variation, nothing to undo or redo
//   409; an unknown path 404; a path with a ".." segment 400; a wrong method 405; a body over the
//   limit 413, without a Content-Length 411. Every request is logged on `log` as one line
//   "editor: <status> <method> <path> (<ms> ms)"; a refused request adds ": <message>"; a 5xx line
//   reads "editor: error: ...".
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

namespace appfab::editor_server {

// A request body is a few hundred bytes (a recipe of a dozen pigments); 64 KiB is two orders of
// magnitude above that and keeps a hostile client from making the server hold megabytes.
inline constexpr std::size_t kMaxRequestBodyBytes = 64 * 1024;
inline constexpr std::size_t kMaxRequestBodyBytesLimit = 16 * 1024 * 1024;

struct ServerOptions {
  std::string listen_address = "127.0.0.1";
  int port = 0;
  std::size_t max_body_bytes = kMaxRequestBodyBytes;
  void validate() const;
};

// A file the page may download (GET /api/download/<name>).
struct Download {
  std::string content_type;
  std::string bytes;
};

// The editing session behind the API. Each call throws appfab::Error for a request it refuses (the
// server maps the code to the status: kInvalidArgument, kFormat, kNotFound -> 400; kUnsupported ->
// 409; anything else -> 500).
class Backend {
 public:
  virtual ~Backend() = default;
  // GET /api/state: the whole state the page shows (docs/editor.md "API").
  virtual nlohmann::json state() = 0;
  // POST /api/choose {"id": "L+"}: the variation becomes the current recipe.
  virtual void choose(const std::string& id) = 0;
  // POST /api/step {"colour_step": ΔE, "translucency_step": s}: either may be absent.
  virtual void set_steps(std::optional<double> colour_step, std::optional<double> translucency_step) = 0;
  virtual void undo() = 0;
  virtual void redo() = 0;
  // POST /api/recipe {"concentrations": {"<pigment>": fraction, ...}}: a new current recipe.
  virtual void set_recipe(const std::map<std::string, double>& concentrations) = 0;
  // POST /api/export {"name": "<stem>"}: writes the recipe and its weighing plan, returns
  // {"files": {...}} (paths written).
  virtual nlohmann::json export_files(const std::string& name) = 0;
  // GET /api/image/<name>.png: the PNG, or nullopt when no image has that name (404).
  virtual std::optional<std::string> image_png(const std::string& name) = 0;
  // GET /api/download/<name>: nullopt when no download has that name (404).
  virtual std::optional<Download> download(const std::string& name) = 0;
};

class Server {
 public:
  Server(Backend& backend, ServerOptions options, std::ostream& log);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int bind();
  void run();
  void stop();
  std::string url() const;
  int port() const { return port_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ServerOptions options_;
  int port_ = -1;
};

}  // namespace appfab::editor_server
