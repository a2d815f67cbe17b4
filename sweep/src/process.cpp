#include "process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

extern char** environ;

namespace dst::sweep {

namespace {

std::vector<char*> ArgvPointers(const std::vector<std::string>& argv) {
  std::vector<char*> pointers;
  for (const std::string& a : argv) pointers.push_back(const_cast<char*>(a.c_str()));
  pointers.push_back(nullptr);
  return pointers;
}

pid_t Spawn(const std::vector<std::string>& argv, posix_spawn_file_actions_t* actions) {
  if (argv.empty()) throw std::runtime_error("empty command");
  std::vector<char*> pointers = ArgvPointers(argv);
  pid_t pid = 0;
  const bool search_path = argv[0].find('/') == std::string::npos;
  int rc = search_path ? ::posix_spawnp(&pid, argv[0].c_str(), actions, nullptr, pointers.data(), environ)
                       : ::posix_spawn(&pid, argv[0].c_str(), actions, nullptr, pointers.data(), environ);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  return ExitCodeOf(status);
}

}  // namespace

int ExitCodeOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 127;
}

pid_t SpawnLogged(const std::vector<std::string>& argv, const std::string& log_path, const std::string& working_dir) {
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  ::posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  ::posix_spawn_file_actions_adddup2(&actions, 1, 2);
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 29))
  if (!working_dir.empty()) ::posix_spawn_file_actions_addchdir_np(&actions, working_dir.c_str());
#endif
  pid_t pid = 0;
  try {
    pid = Spawn(argv, &actions);
  } catch (...) {
    ::posix_spawn_file_actions_destroy(&actions);
    throw;
  }
  ::posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int RunLogged(const std::vector<std::string>& argv, const std::string& log_path) {
  return Wait(SpawnLogged(argv, log_path));
}

int RunCapture(const std::vector<std::string>& argv, std::string* stdout_text) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error("pipe failed");
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  ::posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  ::posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  ::posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = 0;
  try {
    pid = Spawn(argv, &actions);
  } catch (...) {
    ::posix_spawn_file_actions_destroy(&actions);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw;
  }
  ::posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0 && stdout_text) stdout_text->append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  return Wait(pid);
}

std::string SelfExecutable() {
  std::error_code ec;
  auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
  // A binary rebuilt while `dst make` runs leaves the link pointing at
  // "PATH (deleted)"; /proc/self/exe still executes this very binary.
  if (ec || !std::filesystem::exists(path, ec)) return "/proc/self/exe";
  return path.string();
}

}  // namespace dst::sweep
