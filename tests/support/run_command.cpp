#include "run_command.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

extern char** environ;

namespace appfab::testing {
namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

std::string bin_path(const std::string& name) {
  const char* dir = std::getenv("APPFAB_BIN_DIR");
  return std::string(dir && *dir ? dir : APPFAB_TEST_BIN_DIR) + "/" + name;
}

const std::string& appfab() {
  static const std::string path = bin_path("appfab");
  return path;
}

CommandResult run_command(const std::vector<std::string>& argv) {
  char out_tmpl[] = "/tmp/appfab_cmd_out_XXXXXX";
  char err_tmpl[] = "/tmp/appfab_cmd_err_XXXXXX";
  const int out_fd = ::mkstemp(out_tmpl);
  const int err_fd = ::mkstemp(err_tmpl);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_fd, 1);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  CommandResult result;
  const int rc = ::posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == 0) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  } else {
    result.err = "posix_spawn failed for " + argv[0];
  }
  ::close(out_fd);
  ::close(err_fd);
  result.out = slurp(out_tmpl);
  result.err += slurp(err_tmpl);
  ::unlink(out_tmpl);
  ::unlink(err_tmpl);
  return result;
}

}  // namespace appfab::testing
