// The editor's server against a real session (Table A.3's six pigments) on a free loopback port,
// spoken to with httplib::Client: the API as the page uses it, and the requests it must refuse —
// each a 4xx with a JSON message, after which the server still serves.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "appfab/editor_server/server.h"
#include "appfab/editor_server/session.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/png.h"
#include "appfab/recipe/recipe.h"
#include "temp_dir.h"

// After Eigen (through session.h): httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's
// headers included after it.
#include <httplib.h>

namespace appfab::editor_server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class EditorServer : public ::testing::Test {
 protected:
  void SetUp() override {
    fit::write_pigments(pigments_path(), fit::table_a3_pigments());
    SessionInputs inputs;
    inputs.pigments_path = pigments_path();
    inputs.thickness_mm = 10.0;
    inputs.export_dir = (dir_.path / "exports").string();
    session_ = std::make_unique<Session>(inputs);
    server_ = std::make_unique<Server>(*session_, ServerOptions{}, log_);
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(120, 0);  // a loaded machine: generous, the test waits on the reply
    client_->set_connection_timeout(30, 0);
  }
  void TearDown() override {
    client_.reset();
    server_->stop();
    thread_.join();
  }
  std::string pigments_path() const { return (dir_.path / "pigments.json").string(); }

  json state() {
    auto res = client_->Get("/api/state");
    EXPECT_TRUE(res);
    if (!res) return json();
    EXPECT_EQ(res->status, 200);
    return json::parse(res->body);
  }
  httplib::Result post(const std::string& path, const std::string& body) {
    return client_->Post(path.c_str(), body, "application/json");
  }
  // A refused request: its status, a JSON body whose message holds `needle`, and a server that
  // answers the next request.
  void expect_refused(const httplib::Result& res, int status, const std::string& needle) {
    ASSERT_TRUE(res) << httplib::to_string(res.error());
    EXPECT_EQ(res->status, status) << res->body;
    const json doc = json::parse(res->body, nullptr, false);
    ASSERT_TRUE(doc.is_object()) << res->body;
    ASSERT_TRUE(doc.contains("error")) << res->body;
    EXPECT_NE(doc["error"].get<std::string>().find(needle), std::string::npos) << doc["error"];
    EXPECT_EQ(state()["format"], "appfab.editor_state");
  }

  appfab::testing::TempDir dir_{"editor_server"};
  std::ostringstream log_;
  std::unique_ptr<Session> session_;
  std::unique_ptr<Server> server_;
  int port_ = 0;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(EditorServer, ServesTheEmbeddedPage) {
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  for (const char* name : {"index.html", "editor.js", "editor.css"}) {
    auto res = client_->Get((std::string("/") + name).c_str());
    ASSERT_TRUE(res) << name;
    EXPECT_EQ(res->status, 200) << name;
    std::ifstream in(fs::path(APPFAB_EDITOR_WEB_DIR) / name, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(res->body, file) << name << ": the embedded copy differs from web/" << name;
  }
  EXPECT_EQ(page->body.find("http://"), std::string::npos) << "the page loads nothing from elsewhere";
}

TEST_F(EditorServer, StateHasTheCurrentRecipeAndTwelveVariations) {
  const json s = state();
  EXPECT_EQ(s["version"], 1);
  EXPECT_EQ(s["pigments"].size(), 6u);
  EXPECT_EQ(s["variations"].size(), 12u);
  EXPECT_EQ(s["can_undo"], false);
  EXPECT_EQ(s["can_redo"], false);
  EXPECT_EQ(s["thickness_mm"], 10.0);
  EXPECT_EQ(s["current"]["image"], "api/image/current.png?rev=" + std::to_string(s["revision"].get<int>()));
  EXPECT_EQ(s["current"]["image_data"].get<std::string>().rfind("data:image/png;base64,iVBORw0KGgo", 0), 0u)
      << "the PNG itself, base64";
  for (const auto& v : s["variations"]) {
    if (v["available"].get<bool>()) {
      EXPECT_TRUE(v["state"].is_object()) << v["name"];
      EXPECT_TRUE(v["image"].is_string()) << v["name"];
    } else {
      EXPECT_FALSE(v["reason"].get<std::string>().empty()) << v["name"];
      EXPECT_TRUE(v["image"].is_null()) << v["name"];
    }
  }
}

TEST_F(EditorServer, ChooseUndoRedo) {
  const json s0 = state();
  std::string id;
  json chosen;
  for (const auto& v : s0["variations"])
    if (v["available"].get<bool>() && v["kind"] == "colour") {
      id = v["name"];
      chosen = v["state"]["fractions"];
      break;
    }
  ASSERT_FALSE(id.empty()) << "no colour variation is available at the start";
  auto res = post("/api/choose", json{{"id", id}}.dump());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json s1 = json::parse(res->body);
  EXPECT_GT(s1["revision"].get<int>(), s0["revision"].get<int>());
  EXPECT_EQ(s1["current"]["fractions"], chosen);
  EXPECT_TRUE(s1["can_undo"].get<bool>());
  EXPECT_EQ(s1["history"].size(), 2u);
  EXPECT_EQ(s1["history"][1]["label"], id);

  res = post("/api/undo", "");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(json::parse(res->body)["current"]["fractions"], s0["current"]["fractions"]);
  res = post("/api/redo", "{}");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(json::parse(res->body)["current"]["fractions"], chosen);
  expect_refused(post("/api/redo", ""), 409, "nothing to redo");
}

TEST_F(EditorServer, StepSizesChangeTheVariations) {
  const json s0 = state();
  auto res = post("/api/step", R"({"colour_step": 4.0, "translucency_step": 1.5})");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json s1 = json::parse(res->body);
  EXPECT_EQ(s1["steps"]["lab_step"], 4.0);
  EXPECT_EQ(s1["steps"]["sigma_t_scale"], 1.5);
  EXPECT_EQ(s1["current"]["fractions"], s0["current"]["fractions"]) << "a step size is no edit";
  EXPECT_NE(s1["variations"], s0["variations"]);
}

TEST_F(EditorServer, AnUnavailableVariationCannotBeChosen) {
  // A step of 60 ΔE*ab throws most colour variations out of the gamut (negative fractions).
  ASSERT_EQ(post("/api/step", R"({"colour_step": 60})")->status, 200);
  const json s = state();
  std::string id, reason;
  for (const auto& v : s["variations"])
    if (!v["available"].get<bool>()) {
      id = v["name"];
      reason = v["reason"];
      break;
    }
  ASSERT_FALSE(id.empty()) << "a 60 ΔE step left every variation inside the gamut";
  expect_refused(post("/api/choose", json{{"id", id}}.dump()), 409, "unavailable: " + reason);
  EXPECT_EQ(state()["current"]["fractions"], s["current"]["fractions"]);
}

TEST_F(EditorServer, RecipeEditsAreChecked) {
  const json s = state();
  const std::string p = s["pigments"][0];
  auto res = post("/api/recipe", json{{"concentrations", {{p, 0.002}}}}.dump());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_DOUBLE_EQ(json::parse(res->body)["current"]["fractions"][0].get<double>(), 0.002);

  expect_refused(post("/api/recipe", R"({"concentrations": {"unobtainium": 0.01}})"), 400, "unobtainium");
  expect_refused(post("/api/recipe", json{{"concentrations", {{p, -0.01}}}}.dump()), 400,
                 "concentrations." + p + " = -0.01: must be >= 0");
  expect_refused(post("/api/recipe", json{{"concentrations", {{p, 0.5}}}}.dump()), 400, p);
  expect_refused(post("/api/recipe", json{{"concentrations", {{p, "lots"}}}}.dump()), 400,
                 "concentrations." + p + ": must be a number");
  expect_refused(post("/api/recipe", R"({"concentrations": [0.1]})"), 400,
                 "concentrations: must be an object");
  expect_refused(post("/api/recipe", R"({"concentrations": {"base": 0.1}})"), 400,
                 "the base is the remainder");
}

TEST_F(EditorServer, BadRequestsAre4xxWithAMessageAndTheServerKeepsServing) {
  expect_refused(post("/api/choose", "{\"id\": "), 400, "'POST /api/choose'");
  expect_refused(post("/api/choose", "[1, 2]"), 400, "must be an object");
  expect_refused(post("/api/choose", "{}"), 400, "id: missing field");
  expect_refused(post("/api/choose", R"({"id": 7})"), 400, "id: must be a string");
  expect_refused(post("/api/choose", R"({"id": "+Q"})"), 400, "variation '+Q': no such variation");
  expect_refused(post("/api/choose", ""), 400, "'POST /api/choose'");
  expect_refused(post("/api/step", R"({"colour_step": -1})"), 400, "lab_step");
  expect_refused(post("/api/step", R"({"translucency_step": 0.5})"), 400, "sigma_t_scale");
  expect_refused(post("/api/step", R"({})"), 400, "needs colour_step");
  expect_refused(post("/api/undo", ""), 409, "nothing to undo");
  expect_refused(post("/api/export", R"({"name": "../outside"})"), 400, "plain file stem");
  expect_refused(post("/api/export", R"({"name": ""})"), 400, "plain file stem");
  // Nested past the JSON depth limit (64): refused before the document is built.
  expect_refused(post("/api/choose", std::string(100, '[') + std::string(100, ']')), 400, "nest");
  // Static paths that climb out of the page, spelled plainly and percent-encoded.
  expect_refused(client_->Get("/../etc/passwd"), 400, "'..'");
  expect_refused(client_->Get("/api/../index.html"), 400, "'..'");
  expect_refused(client_->Get("/%2e%2e/etc/passwd"), 400, "'..'");
  expect_refused(client_->Get("/api/image/..%2Fsecret.png"), 400, "'..'");
  expect_refused(client_->Get("/nothing-here.html"), 404, "no such path: /nothing-here.html");
  expect_refused(client_->Get("/api/image/+Q.png"), 404, "no image named '+Q'");
  expect_refused(client_->Get("/api/download/secret.txt"), 404, "no download named");
  expect_refused(client_->Get("/api/choose"), 405, "GET is not allowed on /api/choose");
  expect_refused(client_->Delete("/api/state"), 405, "DELETE is not allowed on /api/state");
  expect_refused(client_->Put("/api/nothing", "{}", "application/json"), 404, "no such path");
}

// Sends `request` as it is on a new connection and returns everything the server answers until it
// closes the connection.
std::string raw_exchange(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_EQ(::send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  std::string reply;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return reply;
}

TEST_F(EditorServer, HugeBodiesAreRefusedBeforeTheyAreRead) {
  // 100 MB announced and none sent: the reply comes at once, without waiting for the body.
  std::string reply =
      raw_exchange(port_,
                   "POST /api/recipe HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                   "Content-Length: 100000000\r\n\r\n");
  EXPECT_EQ(reply.rfind("HTTP/1.1 413", 0), 0u) << reply;
  EXPECT_NE(reply.find(R"("error":"request body over the limit of 65536 bytes")"), std::string::npos)
      << reply;
  EXPECT_EQ(state()["format"], "appfab.editor_state");
  // A body without a Content-Length (chunked) is known only once read: refused too.
  reply = raw_exchange(port_,
                       "POST /api/recipe HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                       "Transfer-Encoding: chunked\r\n\r\n");
  EXPECT_EQ(reply.rfind("HTTP/1.1 411", 0), 0u) << reply;
  EXPECT_NE(reply.find("needs a Content-Length"), std::string::npos) << reply;
  EXPECT_EQ(state()["format"], "appfab.editor_state");
  // A body at the limit is read (and refused for its content, not its size).
  expect_refused(post("/api/recipe", std::string(kMaxRequestBodyBytes - 2, ' ') + "{}"), 400,
                 "concentrations");
}

TEST_F(EditorServer, ImagesArePngsOfThePreview) {
  const json s = state();
  auto res = client_->Get("/api/image/current.png");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  const std::string path = (dir_.path / "current.png").string();
  {
    std::ofstream out(path, std::ios::binary);
    out << res->body;
  }
  const ImageF img = read_png(path);
  EXPECT_EQ(img.width, s["current"]["preview"]["width_px"].get<int>());
  EXPECT_EQ(img.height, s["current"]["preview"]["height_px"].get<int>());
  EXPECT_EQ(img.channels, 3);
  // The edge runs down the middle, lit on the left: the left column is brighter than the right.
  EXPECT_GT(img.at(0, 0, 1), img.at(img.width - 1, 0, 1));
  for (const auto& v : s["variations"]) {
    if (!v["image"].is_string()) continue;
    auto vr = client_->Get(("/" + v["image"].get<std::string>()).c_str());
    ASSERT_TRUE(vr);
    EXPECT_EQ(vr->status, 200) << v["name"];
    EXPECT_EQ(vr->body.substr(1, 3), "PNG") << v["name"];
  }
}

TEST_F(EditorServer, ExportWritesTheRecipeAndItsWeighingPlan) {
  const json s = state();
  auto res = post("/api/export", R"({"name": "mix-1"})");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json files = json::parse(res->body)["files"];
  const recipe::Recipe r = recipe::read_recipe(files["recipe"]);
  EXPECT_EQ(r.name, "mix-1");
  EXPECT_DOUBLE_EQ(r.thickness_mm, 10.0);
  const auto& names = s["pigments"];
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double want = s["current"]["fractions"][i];
    const auto it = r.concentrations.find(names[i]);
    EXPECT_DOUBLE_EQ(it == r.concentrations.end() ? 0.0 : it->second, want) << names[i];
  }
  std::ifstream plan_in(files["plan"].get<std::string>());
  const json plan = json::parse(plan_in);
  EXPECT_EQ(plan["format"], "appfab.dilution_plan");
  std::ifstream text_in(files["plan_text"].get<std::string>());
  const std::string text((std::istreambuf_iterator<char>(text_in)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(text.empty());
  // The page's downloads are the same documents.
  auto dl = client_->Get("/api/download/plan.json");
  ASSERT_TRUE(dl);
  EXPECT_EQ(dl->status, 200);
  json downloaded = json::parse(dl->body);
  EXPECT_EQ(downloaded["steps"].back()["id"], "final:recipe");  // the download's recipe is named "recipe"
  downloaded["steps"].back()["id"] = "final:mix-1";
  EXPECT_EQ(downloaded, plan);
  EXPECT_NE(dl->get_header_value("Content-Disposition").find("plan.json"), std::string::npos);
}

TEST_F(EditorServer, ExportNeverReplacesAnInput) {
  // An export folder that holds the pigment file, under a name that would overwrite it.
  SessionInputs inputs;
  inputs.pigments_path = (dir_.path / "exports" / "p.recipe.json").string();
  fs::create_directories(dir_.path / "exports");
  fit::write_pigments(inputs.pigments_path, fit::table_a3_pigments());
  inputs.export_dir = (dir_.path / "exports").string();
  Session session(inputs);
  try {
    session.export_files("p");
    FAIL() << "the export replaced its input";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is the input"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_.path / "exports" / "p.plan.json")) << "all or none";
}

TEST_F(EditorServer, EveryRequestIsLogged) {
  state();
  post("/api/choose", "{}");
  server_->stop();
  thread_.join();
  thread_ = std::thread([] {});
  const std::string log = log_.str();
  EXPECT_NE(log.find("editor: 200 GET /api/state"), std::string::npos) << log;
  EXPECT_NE(log.find("editor: 400 POST /api/choose"), std::string::npos) << log;
  EXPECT_NE(log.find("id: missing field"), std::string::npos) << log;
  EXPECT_EQ(log.find("error:"), std::string::npos) << log;
}

TEST(EditorServerOptions, AreValidated) {
  ServerOptions o;
  o.port = 70000;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.listen_address = "";
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.max_body_bytes = 0;
  EXPECT_THROW(o.validate(), Error);
}

}  // namespace
}  // namespace appfab::editor_server
