// Starting `pingpong serve` as a child process for tests (serve_test, two_servers_test).
#pragma once

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace pingpong::testing {

// Forks and executes `binary serve args…` with standard output and error in the files `out` and
// `err` (truncated), standard input /dev/null, and `env` (name, value pairs) added to its
// environment. Answers the child's pid (-1 when fork failed).
inline pid_t spawn_serve(const std::string& binary, const std::vector<std::string>& args,
                         const std::filesystem::path& out, const std::filesystem::path& err,
                         const std::vector<std::pair<std::string, std::string>>& env = {}) {
  std::vector<std::string> storage = {binary, "serve"};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd_out = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int fd_err = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int fd_in = open("/dev/null", O_RDONLY);
    if (fd_out < 0 || fd_err < 0 || fd_in < 0 || dup2(fd_in, 0) < 0 || dup2(fd_out, 1) < 0 ||
        dup2(fd_err, 2) < 0) {
      _exit(126);
    }
    for (const auto& [name, value] : env) setenv(name.c_str(), value.c_str(), 1);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace pingpong::testing
