// pingpong_soak's child: `pingpong serve` spawned with its output in files (and ASAN_OPTIONS
// tuned for a soak), reaped, and its memory and CPU read from /proc. Header-only, as
// stalled_reader.hpp; soak.cpp's alone.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace pingpong::soak {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline volatile sig_atomic_t g_server_pid = 0;  // for the signal handler: no orphan server on ^C

extern "C" inline void on_signal(int sig) {
  if (g_server_pid > 0) kill(g_server_pid, SIGKILL);
  _exit(128 + sig);
}

// The child's environment: ours, with ASAN_OPTIONS extended. Under AddressSanitizer every freed
// block sits in a quarantine (256 MB by default) before it is reused, so a sanitized server's
// RSS climbs for its first few hundred MB of frees whether it leaks or not, and a 60 s soak would
// measure the quarantine filling up. 16 MB fills within the warm-up (a plan request frees tens of
// KB) and then stays level, which still catches use-after-free of recently freed blocks. The
// option is appended (the last occurrence wins) and ignored by a server built without ASan.
inline std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  std::string asan = "ASAN_OPTIONS=";
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    if (entry.rfind("ASAN_OPTIONS=", 0) == 0) asan = entry + ":";
    else env.push_back(entry);
  }
  env.push_back(asan + "quarantine_size_mb=16");
  return env;
}

inline pid_t spawn_server(const std::string& binary, const std::vector<std::string>& args,
                   const fs::path& out, const fs::path& err) {
  std::vector<std::string> argv_text = {binary, "serve"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<std::string> env_text = child_environment();
  auto pointers = [](std::vector<std::string>& text) {
    std::vector<char*> p;
    for (auto& s : text) p.push_back(s.data());
    p.push_back(nullptr);
    return p;
  };
  std::vector<char*> argv = pointers(argv_text);
  std::vector<char*> envp = pointers(env_text);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, binary.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// The exit status once the child has exited (-1: killed by a signal), nullopt while it runs.
inline std::optional<int> reap(pid_t pid, bool block) {
  int status = 0;
  if (waitpid(pid, &status, block ? 0 : WNOHANG) != pid) return std::nullopt;
  g_server_pid = 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Memory {
  long rss_kb = 0, hwm_kb = 0, anon_kb = 0;
};

inline Memory read_memory(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  Memory m;
  std::string line;
  auto value = [&](const char* key, long& into) {
    if (line.rfind(key, 0) == 0) into = std::strtol(line.c_str() + std::strlen(key), nullptr, 10);
  };
  while (std::getline(in, line)) {
    value("VmRSS:", m.rss_kb);
    value("VmHWM:", m.hwm_kb);
    value("RssAnon:", m.anon_kb);
  }
  return m;
}

// utime + stime of the process [s].
inline double cpu_seconds(pid_t pid) {
  const std::string stat = slurp("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');
  if (paren == std::string::npos) return 0;
  std::istringstream fields(stat.substr(paren + 2));
  std::string skip;
  for (int i = 3; i < 14; ++i) fields >> skip;  // state … cmajflt: fields 3 to 13
  double utime = 0, stime = 0;
  fields >> utime >> stime;
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

inline bool maps_contain(pid_t pid, const std::string& what) {
  return slurp("/proc/" + std::to_string(pid) + "/maps").find(what) != std::string::npos;
}

inline std::string load_average() {
  std::string text = slurp("/proc/loadavg");
  std::istringstream in(text);
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace pingpong::soak
