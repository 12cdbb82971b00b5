#include "appfab/editor_server/server.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <new>
#include <optional>
#include <regex>
#include <string_view>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "embedded_files.h"

namespace appfab::editor_server {

void ServerOptions::validate() const {
  require(!listen_address.empty(), "listen_address: must not be empty");
  require(port >= 0 && port <= 65535, "port", port, "must be in [0, 65535] (0: a free port)");
  require(max_body_bytes >= 1 && max_body_bytes <= kMaxRequestBodyBytesLimit, "max_body_bytes",
          static_cast<double>(max_body_bytes), "must be in [1, 16 MiB]");
}

namespace {

using Clock = std::chrono::steady_clock;

int status_of(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kFormat:
    case ErrorCode::kNotFound: return 400;
    case ErrorCode::kUnsupported: return 409;
    default: return 500;
  }
}

void reply_json(httplib::Response& res, int status, const nlohmann::json& doc) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(doc.dump(), "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& message, std::string_view code) {
  reply_json(res, status, {{"error", message}, {"code", std::string(code)}});
}

// The default reason of a status httplib sets itself (no route, body over the limit, bad request line).
std::string reason_of(int status, const httplib::Request& req, std::size_t max_body_bytes) {
  switch (status) {
    case 404: return "no such path: " + req.path;
    case 405: return req.method + " is not allowed on " + req.path;
    case 413: return "request body over the limit of " + std::to_string(max_body_bytes) + " bytes";
    case 414: return "request line too long";
    default: return "bad request (HTTP " + std::to_string(status) + ")";
  }
}

// True when a segment of the (decoded) path is "..": no static path may climb out of the page.
bool climbs(std::string_view path) {
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find_first_of("/\\", start), path.size());
    if (path.substr(start, end - start) == "..") return true;
    start = end + 1;
  }
  return false;
}

// The body of a POST as a JSON object named "<METHOD> <path>" in messages; an empty body is {}
// for the requests that take no fields (undo, redo).
nlohmann::json body_object(const httplib::Request& req, const std::string& what, bool may_be_empty) {
  if (req.body.empty() && may_be_empty) return nlohmann::json::object();
  nlohmann::json doc = parse_json(req.body, what);
  JsonField(doc, what).object();
  return doc;
}

std::optional<double> optional_number(const JsonField& body, const std::string& key) {
  const auto f = body.find(key);
  if (!f) return std::nullopt;
  return f->number();
}

// A Content-Length value; anything but digits counts as over every limit.
std::uint64_t body_length(const std::string& text) {
  std::uint64_t n = 0;
  if (text.empty() || text.size() > 19) return UINT64_MAX;
  for (const char c : text) {
    if (c < '0' || c > '9') return UINT64_MAX;
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return n;
}

const std::regex kPostRoutes("/api/(choose|step|undo|redo|recipe|export)");
const std::regex kGetRoutes("/api/(state|image/[^/]+\\.png|download/[^/]+)");

}  // namespace

struct Server::Impl {
  Impl(Backend& b, std::ostream& l, std::size_t max_body) : backend(b), log(l), max_body_bytes(max_body) {}
  Backend& backend;
  std::ostream& log;
  std::size_t max_body_bytes;
  std::mutex backend_mutex;
  std::mutex log_mutex;
  httplib::Server http;
  std::mutex run_mutex;
  bool stopping = false;
  bool running = false;
  std::atomic<bool> finished{false};

  // Runs a handler: appfab::Error becomes its 4xx/5xx JSON reply, and nothing escapes to httplib.
  template <typename F>
  httplib::Server::Handler handler(F f) {
    return [this, f](const httplib::Request& req, httplib::Response& res) {
      try {
        f(req, res);
      } catch (const Error& e) {
        reply_error(res, status_of(e.code()), e.what(), error_code_name(e.code()));
      } catch (const std::bad_alloc&) {
        reply_error(res, 500, "out of memory", error_code_name(ErrorCode::kInternal));
      } catch (const std::exception& e) {
        reply_error(res, 500, std::string("internal error: ") + e.what(),
                    error_code_name(ErrorCode::kInternal));
      }
    };
  }

  // A POST that changes the state: its body (a JSON object; `may_be_empty` for the requests without
  // fields) handed to `act` with the backend, under the backend's lock; the reply is the new state.
  template <typename Act>
  void state_change(const std::string& path, bool may_be_empty, Act act) {
    http.Post(path,
              handler([this, path, may_be_empty, act](const httplib::Request& req, httplib::Response& res) {
                const std::string what = "POST " + path;
                const nlohmann::json doc = body_object(req, what, may_be_empty);
                std::lock_guard lock(backend_mutex);
                act(JsonField(doc, what), backend);
                reply_json(res, 200, backend.state());
              }));
  }

  void log_line(const httplib::Request& req, const httplib::Response& res,
                std::optional<Clock::time_point> t0) {
    std::string line = "editor: ";
    if (res.status >= 500) line += "error: ";
    line += std::to_string(res.status) + " " + req.method + " " + req.path;
    if (t0) {
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - *t0).count();
      char buf[32];
      std::snprintf(buf, sizeof buf, " (%.1f ms)", ms);
      line += buf;
    }
    if (res.status >= 400) {
      const nlohmann::json doc = nlohmann::json::parse(res.body, nullptr, false);
      if (doc.is_object() && doc.contains("error") && doc["error"].is_string())
        line += ": " + doc["error"].get<std::string>();
    }
    std::lock_guard lock(log_mutex);
    log << line << std::endl;
  }

  void add_routes();
};

namespace {
thread_local std::optional<Clock::time_point> request_start;
}  // namespace

void Server::Impl::add_routes() {
  http.set_payload_max_length(max_body_bytes);
  http.set_keep_alive_timeout(2);

  http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    request_start = Clock::now();
    // The body limit, before the body is read: a Content-Length over it is refused, and a body
    // without one (chunked) too, since its size is known only once it has been read.
    if (req.has_header("Transfer-Encoding") && !req.has_header("Content-Length")) {
      res.set_header("Connection", "close");
      reply_error(
          res, 411,
          "a request body needs a Content-Length (at most " + std::to_string(max_body_bytes) + " bytes)",
          error_code_name(ErrorCode::kInvalidArgument));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Content-Length") &&
        body_length(req.get_header_value("Content-Length")) > max_body_bytes) {
      res.set_header("Connection", "close");
      reply_error(res, 413, reason_of(413, req, max_body_bytes),
                  error_code_name(ErrorCode::kInvalidArgument));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (climbs(req.path)) {
      reply_error(res, 400, "path '" + req.path + "': a '..' segment is not allowed",
                  error_code_name(ErrorCode::kInvalidArgument));
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // httplib's own refusals (no route, body over the limit) get the same JSON body as ours.
  http.set_error_handler(
      httplib::Server::HandlerWithResponse([this](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        const std::string_view code =
            error_code_name(res.status == 404 ? ErrorCode::kNotFound : ErrorCode::kInvalidArgument);
        reply_error(res, res.status, reason_of(res.status, req, max_body_bytes), code);
        return httplib::Server::HandlerResponse::Handled;
      }));
  http.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    reply_error(res, 500, "internal error", error_code_name(ErrorCode::kInternal));
  });
  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    log_line(req, res, request_start);
    request_start.reset();
  });

  http.Get("/api/state", handler([this](const httplib::Request&, httplib::Response& res) {
             std::lock_guard lock(backend_mutex);
             reply_json(res, 200, backend.state());
           }));
  http.Get(R"(/api/image/([^/]+)\.png)", handler([this](const httplib::Request& req, httplib::Response& res) {
             std::optional<std::string> png;
             {
               std::lock_guard lock(backend_mutex);
               png = backend.image_png(req.matches[1]);
             }
             if (!png)
               return reply_error(res, 404, "no image named '" + std::string(req.matches[1]) + "'",
                                  error_code_name(ErrorCode::kNotFound));
             res.set_header("Cache-Control", "no-cache");
             res.set_content(std::move(*png), "image/png");
           }));
  http.Get(R"(/api/download/([^/]+))", handler([this](const httplib::Request& req, httplib::Response& res) {
             const std::string name = req.matches[1];
             std::optional<Download> d;
             {
               std::lock_guard lock(backend_mutex);
               d = backend.download(name);
             }
             if (!d)
               return reply_error(res, 404, "no download named '" + name + "'",
                                  error_code_name(ErrorCode::kNotFound));
             res.set_header("Cache-Control", "no-store");
             res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
             res.set_content(std::move(d->bytes), d->content_type);
           }));

  state_change("/api/choose", false, [](const JsonField& body, Backend& b) { b.choose(body["id"].text()); });
  state_change("/api/step", false, [](const JsonField& body, Backend& b) {
    const auto colour = optional_number(body, "colour_step");
    const auto translucency = optional_number(body, "translucency_step");
    if (!colour && !translucency) body.fail("needs colour_step, translucency_step or both");
    b.set_steps(colour, translucency);
  });
  state_change("/api/undo", true, [](const JsonField&, Backend& b) { b.undo(); });
  state_change("/api/redo", true, [](const JsonField&, Backend& b) { b.redo(); });
  state_change("/api/recipe", false, [](const JsonField& body, Backend& b) {
    const JsonField concentrations = body["concentrations"].object();
    std::map<std::string, double> c;
    for (const auto& [name, value] : concentrations.json().items()) c[name] = concentrations[name].number();
    b.set_recipe(c);
  });
  http.Post("/api/export", handler([this](const httplib::Request& req, httplib::Response& res) {
              const std::string what = "POST /api/export";
              const nlohmann::json doc = body_object(req, what, true);
              const std::string name = JsonField(doc, what).text_or("name", "recipe");
              std::lock_guard lock(backend_mutex);
              reply_json(res, 200, backend.export_files(name));
            }));

  // Static files, and the methods each path does not take.
  http.Get(".*", handler([this](const httplib::Request& req, httplib::Response& res) {
             if (std::regex_match(req.path, kPostRoutes))
               return reply_error(res, 405, reason_of(405, req, max_body_bytes),
                                  error_code_name(ErrorCode::kInvalidArgument));
             const std::string path = req.path == "/" ? "index.html" : req.path.substr(1);
             const EmbeddedFile* file = find_embedded_file(path);
             if (!file)
               return reply_error(res, 404, reason_of(404, req, max_body_bytes),
                                  error_code_name(ErrorCode::kNotFound));
             res.set_header("Cache-Control", "no-cache");
             res.set_content(reinterpret_cast<const char*>(file->bytes), file->size,
                             std::string(content_type_of(path)));
           }));
  const auto not_here = handler([this](const httplib::Request& req, httplib::Response& res) {
    const bool known = std::regex_match(req.path, kPostRoutes) || std::regex_match(req.path, kGetRoutes) ||
                       req.path == "/" || find_embedded_file(req.path.substr(1)) != nullptr;
    const int status = known ? 405 : 404;
    reply_error(res, status, reason_of(status, req, max_body_bytes),
                error_code_name(known ? ErrorCode::kInvalidArgument : ErrorCode::kNotFound));
  });
  http.Post(".*", not_here);
  http.Put(".*", not_here);
  http.Patch(".*", not_here);
  http.Delete(".*", not_here);
}

Server::Server(Backend& backend, ServerOptions options, std::ostream& log)
    : impl_(std::make_unique<Impl>(backend, log, options.max_body_bytes)), options_(std::move(options)) {
  options_.validate();
  impl_->add_routes();
}

Server::~Server() = default;

int Server::bind() {
  const std::string& host = options_.listen_address;
  if (options_.port == 0) {
    port_ = impl_->http.bind_to_any_port(host);
  } else {
    port_ = impl_->http.bind_to_port(host, options_.port) ? options_.port : -1;
  }
  if (port_ <= 0) {
    port_ = -1;
    throw Error(ErrorCode::kIo, "--listen " + host + " --port " + std::to_string(options_.port) +
                                    ": cannot listen there (address not on this machine, or port in use)");
  }
  return port_;
}

void Server::run() {
  if (port_ < 0) throw Error(ErrorCode::kInternal, "editor server: run() before bind()");
  {
    std::lock_guard lock(impl_->run_mutex);
    if (impl_->stopping) return;
    impl_->running = true;
  }
  impl_->http.listen_after_bind();
  impl_->finished = true;
}

void Server::stop() {
  {
    std::lock_guard lock(impl_->run_mutex);
    impl_->stopping = true;
    if (!impl_->running) return;  // run() will not start serving
  }
  // run() has begun: wait until httplib serves (it ignores a stop() before that), then stop it.
  while (!impl_->http.is_running() && !impl_->finished)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  impl_->http.stop();
}

std::string Server::url() const {
  const std::string& host = options_.listen_address;
  const bool v6 = host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port_) + "/";
}

}  // namespace appfab::editor_server
