// `appfab editor` refusing to start: usage errors exit 2, bad values and files exit 1 naming them
// (docs/conventions.md). Serving, the page and a clean stop on SIGTERM are the browser test's
// (editor.test.mjs); the API is host_tools/editor/tests.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <vector>

#include "appfab/fit/pigments.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab {
namespace {

using testing::appfab;
using testing::run_command;

class EditorCli : public ::testing::Test {
 protected:
  void SetUp() override { fit::write_pigments(pigments_, fit::table_a3_pigments()); }
  testing::TempDir dir_{"editor_cli"};
  std::string pigments_ = dir_ / "pigments.json";
};

TEST_F(EditorCli, UsageErrorsExit2) {
  EXPECT_EQ(run_command({appfab(), "editor"}).exit_code, 2) << "--pigments is required";
  EXPECT_EQ(run_command({appfab(), "editor", "--pigments", pigments_, "--port", "http"}).exit_code, 2);
  EXPECT_EQ(run_command({appfab(), "editor", "--pigments", pigments_, "--port", "-1"}).exit_code, 1);
}

TEST_F(EditorCli, BadValuesAndFilesExit1NamingThem) {
  auto r = run_command({appfab(), "editor", "--pigments", pigments_, "--port", "70000"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("port = 70000"), std::string::npos) << r.err;
  r = run_command({appfab(), "editor", "--pigments", dir_ / "missing.json", "--port", "0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  r = run_command({appfab(), "editor", "--pigments", pigments_, "--port", "0", "--lab-step", "-1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("lab_step = -1"), std::string::npos) << r.err;
  r = run_command({appfab(), "editor", "--pigments", pigments_, "--port", "0", "--illuminant", "F99"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("F99"), std::string::npos) << r.err;
  r = run_command({appfab(), "editor", "--pigments", pigments_, "--port", "0", "--listen", "192.0.2.1"});
  EXPECT_EQ(r.exit_code, 1) << "an address not on this machine (TEST-NET-1)";
  EXPECT_NE(r.err.find("--listen 192.0.2.1"), std::string::npos) << r.err;
}

TEST_F(EditorCli, APortInUseIsAnError) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::string port = std::to_string(ntohs(addr.sin_port));
  const auto r = run_command({appfab(), "editor", "--pigments", pigments_, "--port", port});
  ::close(fd);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--port " + port + ": cannot listen there"), std::string::npos) << r.err;
}

// Another interface than loopback: served with a warning; Ctrl-C (SIGINT) stops it, exit 0.
TEST_F(EditorCli, ListenElsewhereWarnsAndCtrlCStopsCleanly) {
  int err_pipe[2];
  ASSERT_EQ(::pipe(err_pipe), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  posix_spawn_file_actions_addclose(&actions, err_pipe[0]);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  const std::vector<std::string> args = {appfab(), "editor", "--pigments", pigments_,
                                         "--port", "0",      "--listen",   "0.0.0.0"};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  ::close(err_pipe[1]);
  // Read stderr until the server says it serves (it warns before that), however long that takes.
  std::string err;
  char buf[512];
  for (ssize_t n;
       err.find("(Ctrl-C stops)") == std::string::npos && (n = ::read(err_pipe[0], buf, sizeof buf)) > 0;)
    err.append(buf, static_cast<std::size_t>(n));
  EXPECT_NE(err.find("warning: listening on 0.0.0.0"), std::string::npos) << err;
  EXPECT_NE(err.find("no authentication"), std::string::npos) << err;
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  for (ssize_t n; (n = ::read(err_pipe[0], buf, sizeof buf)) > 0;)
    err.append(buf, static_cast<std::size_t>(n));
  ::close(err_pipe[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 0) << err;
  EXPECT_NE(err.find("appfab editor: stopped"), std::string::npos) << err;
}

}  // namespace
}  // namespace appfab
