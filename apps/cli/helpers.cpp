#include "helpers.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "commands.h"

namespace segue::cli {
namespace {
int g_argc = 0;
char** g_argv = nullptr;
}  // namespace

void remember_arguments(int argc, char** argv) {
  g_argc = argc;
  g_argv = argv;
}

std::string helper_path(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  for (const fs::path& p : {self.parent_path() / name, self.parent_path().parent_path() / "libexec" / "segue" / name})
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  return "";
}

int exec_helper(const std::string& name) {
  const std::string path = helper_path(name);
  if (path.empty()) {
    std::fprintf(stderr, "segue: %s is not installed beside segue (this build has no %s; see the configure messages)\n", name.c_str(),
                 name == "segue-mpi"        ? "Open MPI"
                     : name == "segue-view" ? "viewer"
                                            : "headless rendering");
    return kUsage;
  }
  std::vector<char*> args{const_cast<char*>(path.c_str())};
  for (int i = 1; i < g_argc; ++i) args.push_back(g_argv[i]);
  args.push_back(nullptr);
  std::fflush(nullptr);
  ::execv(path.c_str(), args.data());
  std::fprintf(stderr, "segue: cannot run %s: %s\n", path.c_str(), std::strerror(errno));
  return kInternal;
}

int run_helper(const std::string& name, const std::vector<std::string>& args) {
  const std::string path = helper_path(name);
  if (path.empty()) return -1;
  std::vector<char*> argv{const_cast<char*>(path.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return kInternal;
  if (pid == 0) {
    ::execv(path.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
  return WIFEXITED(status) ? WEXITSTATUS(status) : kInternal;
}

void add_helper_command(CLI::App& app, const std::string& name, const std::string& description, const std::string& helper, int& rc) {
  auto* c = app.add_subcommand(name, description);
  c->set_help_flag();  // --help goes to the helper
  c->allow_extras();
  c->prefix_command();
  c->callback([helper, &rc] { rc = exec_helper(helper); });
}

}  // namespace segue::cli
