#pragma once
// Child processes for lirf's programs (POSIX): spawn_process(program, args, log) starts one with
// stdin on /dev/null and stdout and stderr on `log`; wait_process(pid) waits for it;
// exit_code(status) reads a waitpid status as a shell does (128 + N when killed by signal N);
// find_on_path(name) looks a program up in PATH. posix_spawn, not fork: a process with threads
// or an MPI library in it may start children this way safely.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lirf/core/error.hpp"

extern char** environ;  // POSIX: the environment a child inherits

namespace lirf {

inline pid_t spawn_process(const std::filesystem::path& program, const std::vector<std::string>& args,
                           const std::filesystem::path& log) {
  std::vector<std::string> words{program.string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("spawn_process", "cannot start " + program.string(), std::strerror(rc));
  return pid;
}

inline int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

// Waits for `pid` to end; its exit code.
inline int wait_process(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error("wait_process", "waitpid failed", std::strerror(errno));
  return exit_code(status);
}

inline std::optional<std::filesystem::path> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  const std::string all = path;
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t colon = std::min(all.find(':', start), all.size());
    const std::filesystem::path candidate = std::filesystem::path(all.substr(start, colon - start)) / name;
    if (colon > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = colon + 1;
  }
  return std::nullopt;
}

}  // namespace lirf
