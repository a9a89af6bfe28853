// A TCP proxy for tests (issue 20) between a client and a Unix socket (the throw-away PostgreSQL's,
// tests/support/postgres_server.hpp, which listens on no TCP port), on its own thread, that can be
// switched to a blackhole: the connections stay open but no byte is forwarded either way, and new
// ones are accepted but never answered (nothing is connected behind them) until it forwards
// again. The kernel still acknowledges what the client sends (the proxy's socket takes it in), so
// this is a network path that stays up and goes silent (a proxy, a NAT or a balancer in the way,
// a stuck server), not a cable pulled: TCP's own timeouts (keepalives, tcp_user_timeout) cannot
// see it, and only the client's own answer deadline can.
//
// silence_open_connections() makes only the connections open now silent, for good, and goes on
// forwarding new ones: one path of several going silent (a stuck NAT entry), the way back to the
// database fine for a new connection.
//
// refuse() closes each new connection as soon as it is accepted (the database's port answers and
// hangs up: a connection attempt fails at once), and abandon_open_connections() ends the client
// side of the connections open now while their server side stays open, never read nor written,
// until the proxy is destroyed: the client sees its connection end, the database's session behind
// it sees nothing and goes on (a COMMIT it runs finishes and holds its locks until then).
//
// It listens on 127.0.0.1, a free port (port()), and forwards only the connections of this
// process's user (their socket's owner in /proc/net/tcp): the server behind it trusts whoever
// reaches its socket, and other users of the machine must not reach it through the port.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace pingpong::testing {

class BlackholeProxy {
 public:
  explicit BlackholeProxy(std::string unix_socket) : target_(std::move(unix_socket)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listener_ < 0) throw std::runtime_error("proxy: socket: " + error());
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof a;
    if (::bind(listener_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listener_, 64) != 0 ||
        ::getsockname(listener_, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
      const std::string why = error();
      ::close(listener_);
      throw std::runtime_error("proxy: listen: " + why);
    }
    port_ = ntohs(a.sin_port);
    if (::pipe2(wake_, O_CLOEXEC) != 0) {
      ::close(listener_);
      throw std::runtime_error("proxy: pipe: " + error());
    }
    thread_ = std::thread([this] { run(); });
  }
  ~BlackholeProxy() {
    stopping_ = true;
    wake();
    thread_.join();
    for (auto& p : pairs_) close_pair(p);
    for (const int s : abandoned_) ::close(s);
    ::close(listener_);
    ::close(wake_[0]);
    ::close(wake_[1]);
  }
  BlackholeProxy(const BlackholeProxy&) = delete;
  BlackholeProxy& operator=(const BlackholeProxy&) = delete;

  int port() const { return port_; }
  // A PostgreSQL URL of database `name` on the server behind it, through the proxy (user
  // pingpong, as tests/support/postgres_server.hpp's), with `query` after a "?" when given.
  std::string url(const std::string& name, const std::string& query = "") const {
    return "postgresql://pingpong@127.0.0.1:" + std::to_string(port_) + "/" + name +
           (query.empty() ? "" : "?" + query);
  }
  // Stops forwarding (true) or forwards again (false), what was held included.
  void blackhole(bool on) { set(blackholed_, on); }
  // Silences the connections open now (accepted ones included): no byte of theirs is forwarded
  // either way from the return on, and they stay open until the proxy is destroyed; new ones are
  // forwarded as usual (unless blackholed).
  void silence_open_connections() { ask(silence_asked_, silence_done_); }
  // Closes new connections as soon as they are accepted (true), or forwards them again (false).
  void refuse(bool on) { set(refusing_, on); }
  // Ends the client side of the connections open now, from the return on; their server side
  // stays open and silent until the proxy is destroyed. New ones are handled as usual.
  void abandon_open_connections() { ask(abandon_asked_, abandon_done_); }
  // How many connections it accepted (refused ones included).
  int accepted() const { return accepted_; }

 private:
  struct Pair {
    int client = -1;
    int server = -1;      // -1: accepted while blackholed, not connected behind yet
    bool silent = false;  // silence_open_connections(): never forwarded again
  };

  static std::string error() { return std::strerror(errno); }
  // A switch of the proxy's thread's, seen from its next round on.
  void set(std::atomic<bool>& flag, bool on) {
    flag = on;
    wake();
  }
  // Asks the proxy's thread for what `asked` counts (under the mutex) and waits until it has
  // done it (`done`, which it raises to `asked` then).
  void ask(int& asked, const int& done) {
    std::unique_lock lock(silence_mutex_);
    const int n = ++asked;
    wake();
    silenced_.wait(lock, [&] { return done >= n; });
  }
  void wake() const {
    const char c = 0;
    [[maybe_unused]] const auto r = ::write(wake_[1], &c, 1);
  }
  static void close_pair(Pair& p) {
    if (p.client >= 0) ::close(p.client);
    if (p.server >= 0) ::close(p.server);
    p.client = p.server = -1;
  }
  int connect_target() const {
    const int s = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (s < 0) return -1;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", target_.c_str());
    if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(s);
      return -1;
    }
    return s;
  }
  // Whether the TCP connection `fd` accepted comes from a socket of this process's user: its
  // line in /proc/net/tcp (local address = the peer's, remote = ours) names the owner's uid.
  static bool own_user(int fd) {
    sockaddr_in peer{}, self{};
    socklen_t n = sizeof peer, m = sizeof self;
    if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &n) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&self), &m) != 0) {
      return false;
    }
    auto hex = [](const sockaddr_in& a) {  // as /proc/net/tcp writes it: 0100007F:1F90
      char buf[16];
      std::snprintf(buf, sizeof buf, "%08X:%04X", a.sin_addr.s_addr, ntohs(a.sin_port));
      return std::string(buf);
    };
    const std::string local = hex(peer), remote = hex(self);
    std::ifstream tcp("/proc/net/tcp");
    std::string line;
    std::getline(tcp, line);  // the header
    while (std::getline(tcp, line)) {
      std::istringstream in(line);
      std::string slot, l, r, state, queues, timer, retransmits;
      long uid = -1;
      in >> slot >> l >> r >> state >> queues >> timer >> retransmits >> uid;
      if (l == local && r == remote) return uid == static_cast<long>(::geteuid());
    }
    return false;
  }
  // Copies what is waiting on `from` to `to`; false when `from` ended (or either failed).
  static bool forward(int from, int to) {
    char buf[65536];
    const ssize_t got = ::read(from, buf, sizeof buf);
    if (got <= 0) return got < 0 && (errno == EINTR || errno == EAGAIN);
    for (ssize_t sent = 0; sent < got;) {
      const ssize_t w = ::write(to, buf + sent, static_cast<std::size_t>(got - sent));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return false;
      sent += w;
    }
    return true;
  }
  void run() {
    while (!stopping_) {
      {
        std::lock_guard lock(silence_mutex_);
        if (silence_done_ < silence_asked_) {
          for (auto& p : pairs_) p.silent = true;
          silence_done_ = silence_asked_;
          silenced_.notify_all();
        }
        if (abandon_done_ < abandon_asked_) {
          for (auto& p : pairs_) {
            if (p.server >= 0) abandoned_.push_back(p.server);
            p.server = -1;
            close_pair(p);
          }
          abandon_done_ = abandon_asked_;
          silenced_.notify_all();
        }
      }
      const bool holding = blackholed_;
      if (!holding) {  // forwarding again: what was accepted meanwhile is connected now
        for (auto& p : pairs_) {
          if (!p.silent && p.server < 0 && (p.server = connect_target()) < 0) close_pair(p);
        }
      }
      std::erase_if(pairs_, [](const Pair& p) { return p.client < 0; });
      std::vector<pollfd> fds{{wake_[0], POLLIN, 0}, {listener_, POLLIN, 0}};
      std::vector<std::size_t> polled;  // the pairs forwarded; accepted ones come after
      for (std::size_t k = 0; !holding && k < pairs_.size(); ++k) {
        if (pairs_[k].silent) continue;
        polled.push_back(k);
        fds.push_back({pairs_[k].client, POLLIN, 0});
        fds.push_back({pairs_[k].server, POLLIN, 0});
      }
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        return;
      }
      if (fds[0].revents != 0) {
        char drain[64];
        [[maybe_unused]] const auto r = ::read(wake_[0], drain, sizeof drain);
      }
      if ((fds[1].revents & POLLIN) != 0) {
        const int c = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
        if (c >= 0) {
          ++accepted_;
          if (!own_user(c) || refusing_) {
            ::close(c);
          } else {
            Pair p;
            p.client = c;
            if (!blackholed_ && (p.server = connect_target()) < 0) {
              ::close(c);
            } else {
              pairs_.push_back(p);
            }
          }
        }
      }
      if (holding || blackholed_) continue;  // switched meanwhile: nothing more is forwarded
      for (std::size_t i = 0; i < polled.size(); ++i) {
        Pair& p = pairs_[polled[i]];
        const pollfd& c = fds[2 + 2 * i];
        const pollfd& s = fds[3 + 2 * i];
        bool open = true;
        if ((c.revents & (POLLIN | POLLHUP | POLLERR)) != 0) open = forward(p.client, p.server);
        if (open && (s.revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
          open = forward(p.server, p.client);
        }
        if (!open) close_pair(p);
      }
    }
  }

  std::string target_;
  int listener_ = -1;
  int port_ = 0;
  int wake_[2] = {-1, -1};
  std::atomic<bool> blackholed_{false};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> refusing_{false};
  std::vector<int> abandoned_;  // the server side of abandoned connections (the thread's)
  std::atomic<int> accepted_{0};
  std::vector<Pair> pairs_;  // the proxy's thread's
  std::mutex silence_mutex_;
  std::condition_variable silenced_;
  int silence_asked_ = 0, silence_done_ = 0;  // silence_open_connections()'s, under the mutex
  int abandon_asked_ = 0, abandon_done_ = 0;  // abandon_open_connections()'s, under the mutex
  std::thread thread_;
};

}  // namespace pingpong::testing
