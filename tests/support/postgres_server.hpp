// A throw-away PostgreSQL for tests (issue 20): initdb into a temporary folder, a free port on
// loopback, pg_ctl start, removed (stopped and deleted) by the destructor. The server runs as
// the calling user, or as `nobody` when the tests run as root (initdb refuses root), with trust
// authentication on 127.0.0.1 only and the superuser `pingpong`. Finds Debian's server under
// /usr/lib/postgresql/<version>/bin (postgresql-15); available() is false without one, and a test
// then skips, saying why.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace pingpong::testing {

class PostgresServer {
 public:
  PostgresServer() {
    bin_ = find_bindir();
    if (bin_.empty()) {
      why_ = "no PostgreSQL server (initdb under /usr/lib/postgresql/*/bin): install postgresql-15";
      return;
    }
    char tmpl[] = "/tmp/pingpong_pg.XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp failed");
    root_ = tmpl;
    const std::string data = (root_ / "data").string();
    run_as_ = ::geteuid() == 0 ? "nobody" : "";
    if (!run_as_.empty()) {
      const passwd* pw = ::getpwnam(run_as_.c_str());
      if (pw == nullptr) throw std::runtime_error("no user " + run_as_ + " to run PostgreSQL as");
      std::filesystem::permissions(root_, std::filesystem::perms::owner_all);
      if (::chown(root_.c_str(), pw->pw_uid, pw->pw_gid) != 0) {
        throw std::runtime_error("cannot hand " + root_.string() + " to " + run_as_);
      }
    }
    port_ = free_port();
    run(bin_ + "/initdb -D " + data + " -U pingpong --auth=trust --encoding=UTF8 --no-sync -N");
    run(bin_ + "/pg_ctl -D " + data + " -l " + (root_ / "log").string() + " -w -t 60 -o \"-p " +
        std::to_string(port_) + " -k " + root_.string() +
        " -c listen_addresses=127.0.0.1 -c fsync=off\" start");
    started_ = true;
  }
  ~PostgresServer() {
    if (started_) {
      std::system(
          (as_user(bin_ + "/pg_ctl -D " + (root_ / "data").string() + " -m immediate -w stop") +
           " >/dev/null 2>&1")
              .c_str());
    }
    std::error_code ignored;
    if (!root_.empty()) std::filesystem::remove_all(root_, ignored);
  }
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  bool available() const { return started_; }
  const std::string& why_not() const { return why_; }
  int port() const { return port_; }
  // A URL for database `name` (created by create_database, or "postgres").
  std::string url(const std::string& name = "postgres") const {
    return "postgresql://pingpong@127.0.0.1:" + std::to_string(port_) + "/" + name;
  }
  void create_database(const std::string& name) const {
    run(bin_ + "/createdb -h 127.0.0.1 -p " + std::to_string(port_) + " -U pingpong " + name);
  }

 private:
  static std::string find_bindir() {
    std::error_code ec;
    for (const auto& dir : std::filesystem::directory_iterator("/usr/lib/postgresql", ec)) {
      const auto bin = dir.path() / "bin";
      if (std::filesystem::exists(bin / "initdb") && std::filesystem::exists(bin / "pg_ctl")) {
        return bin.string();
      }
    }
    return "";
  }
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      if (fd >= 0) ::close(fd);
      throw std::runtime_error("no free port on loopback");
    }
    ::close(fd);
    return ntohs(a.sin_port);
  }
  std::string as_user(const std::string& command) const {
    return run_as_.empty() ? command : "runuser -u " + run_as_ + " -- " + command;
  }
  void run(const std::string& command) const {
    const std::string line = as_user(command) + " >>" + (root_ / "setup.log").string() + " 2>&1";
    if (std::system(line.c_str()) != 0) {
      throw std::runtime_error("`" + command + "` failed; see " + (root_ / "setup.log").string());
    }
  }

  std::string bin_, why_, run_as_;
  std::filesystem::path root_;
  int port_ = 0;
  bool started_ = false;
};

}  // namespace pingpong::testing
