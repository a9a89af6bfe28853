// A child process with its standard input and output on pipes that the test holds open: write a
// line, read the answer line, write the next. Every read and the final wait are bounded, so a
// program that waits for more input (or for the end of it) fails the test instead of hanging it;
// the bounds are generous (a slow sanitized build), and no assertion is about time.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace pingpong::testing {

class PipeChild {
 public:
  // Runs argv[0] with argv; its standard error goes to `err_file`.
  PipeChild(const std::vector<std::string>& argv, const std::filesystem::path& err_file) {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) return;
    std::vector<std::string> storage = argv;
    std::vector<char*> args;
    for (auto& a : storage) args.push_back(a.data());
    args.push_back(nullptr);
    const std::string err = err_file.string();
    pid_ = fork();
    if (pid_ == 0) {
      const int fd_err = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      if (fd_err < 0 || dup2(in[0], 0) < 0 || dup2(out[1], 1) < 0 || dup2(fd_err, 2) < 0) {
        _exit(126);
      }
      close(in[0]);
      close(in[1]);
      close(out[0]);
      close(out[1]);
      execv(args[0], args.data());
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_child_ = in[1];
    from_child_ = out[0];
    signal(SIGPIPE, SIG_IGN);  // a child that exits early: write() fails instead
  }

  ~PipeChild() {
    close_stdin();
    if (from_child_ >= 0) close(from_child_);
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  PipeChild(const PipeChild&) = delete;
  PipeChild& operator=(const PipeChild&) = delete;

  bool started() const { return pid_ > 0 && to_child_ >= 0 && from_child_ >= 0; }

  bool write(const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(to_child_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }

  // The next line of the child's standard output (without its "\n"); nullopt when none came
  // within `limit` or the output ended first.
  std::optional<std::string> read_line(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (;;) {
      if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      if (!fill(deadline)) return std::nullopt;
    }
  }

  // Everything left on the child's standard output until it closes it (nullopt: not within
  // `limit`).
  std::optional<std::string> read_to_end(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!eof_) {
      if (!fill(deadline) && !eof_) return std::nullopt;
    }
    std::string out;
    out.swap(buffer_);
    return out;
  }

  void close_stdin() {
    if (to_child_ >= 0) close(to_child_);
    to_child_ = -1;
  }

  // The exit status; -1 when the child did not exit within `limit` (it is then killed) or was
  // killed by a signal.
  int wait(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    for (;;) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) break;
      if (r < 0 || std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        exited_ = true;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling, not an assertion
    }
    exited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  // Reads what is there into buffer_; false at the deadline or at the end of the output.
  bool fill(std::chrono::steady_clock::time_point deadline) {
    if (eof_) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{from_child_, POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) return true;
    if (ready <= 0) return false;
    char chunk[4096];
    const ssize_t n = read(from_child_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) return true;
    if (n <= 0) {
      eof_ = true;
      return false;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  bool exited_ = false;
  bool eof_ = false;
  std::string buffer_;
};

}  // namespace pingpong::testing
