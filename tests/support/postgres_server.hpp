// A throw-away PostgreSQL for tests (issue 20): initdb into a temporary folder, pg_ctl start,
// stopped and deleted by the destructor. It listens on a Unix socket in that folder only (no
// TCP: the folder is its owner's alone, so trust authentication reaches no one else), as the
// calling user, or as `nobody` when the tests run as root (initdb refuses root), superuser
// `pingpong`. A folder left by a test process that died (its owner.pid not running) is stopped
// and deleted by the next fixture. Finds Debian's server under /usr/lib/postgresql/<version>/bin
// (postgresql-15); available() is false without one, and a test then skips, saying why.
#pragma once

#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
    remove_abandoned();
    char tmpl[] = "/tmp/pingpong_pg.XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp failed");
    root_ = tmpl;
    std::ofstream(root_ / "owner.pid") << ::getpid() << "\n";
    try {
      initialise();
    } catch (...) {
      stop_and_remove();
      throw;
    }
  }
  ~PostgresServer() { stop_and_remove(); }
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  bool available() const { return started_; }
  const std::string& why_not() const { return why_; }
  // A URL for database `name` (created by create_database, or "postgres"), through the socket.
  std::string url(const std::string& name = "postgres") const {
    return "postgresql://pingpong@/" + name + "?host=" + root_.string() +
           "&port=" + std::to_string(kPort);
  }
  // The Unix socket it listens on (a TCP proxy's target: tests/support/blackhole_proxy.hpp).
  std::string socket_path() const {
    return (root_ / (".s.PGSQL." + std::to_string(kPort))).string();
  }
  // Stops the server as an operator's restart does (`pg_ctl stop -m fast`: its sessions are
  // ended, their open transactions rolled back), and start() brings it back on the same data
  // and socket: a test of what the clients do meanwhile.
  void stop() { run(bin_ + "/pg_ctl -D " + (root_ / "data").string() + " -m fast -w -t 60 stop"); }
  void start() { launch(); }
  void create_database(const std::string& name) const {
    run(bin_ + "/createdb -h " + root_.string() + " -p " + std::to_string(kPort) + " -U pingpong " +
        name);
  }

 private:
  static constexpr int kPort = 5432;  // only names the socket file: no TCP

  void initialise() {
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
    run(bin_ + "/initdb -D " + data + " -U pingpong --auth=trust --encoding=UTF8 --no-sync -N");
    started_ = true;  // from here on the destructor stops it, whatever happens
    launch();
  }
  void launch() const {
    run(bin_ + "/pg_ctl -D " + (root_ / "data").string() + " -l " + (root_ / "log").string() +
        " -w -t 60 -o \"-p " + std::to_string(kPort) + " -k " + root_.string() +
        " -c listen_addresses='' -c fsync=off\" start");
  }
  void stop_and_remove() {
    if (started_) {
      std::system(
          (as_user(bin_ + "/pg_ctl -D " + (root_ / "data").string() + " -m immediate -w stop") +
           " >/dev/null 2>&1")
              .c_str());
      started_ = false;
    }
    std::error_code ignored;
    if (!root_.empty()) std::filesystem::remove_all(root_, ignored);
  }
  // Stops and deletes the servers of test processes that died without their destructor.
  void remove_abandoned() const {
    std::error_code ec;
    for (const auto& dir : std::filesystem::directory_iterator("/tmp", ec)) {
      if (dir.path().filename().string().rfind("pingpong_pg.", 0) != 0) continue;
      long owner = 0;
      std::ifstream(dir.path() / "owner.pid") >> owner;
      if (owner <= 0 || ::kill(static_cast<pid_t>(owner), 0) == 0 || errno != ESRCH) continue;
      struct stat st {};
      std::string user;
      if (::stat(dir.path().c_str(), &st) == 0 && st.st_uid != ::geteuid()) {
        const passwd* pw = ::getpwuid(st.st_uid);
        if (pw == nullptr) continue;
        user = std::string("runuser -u ") + pw->pw_name + " -- ";
      }
      std::system((user + bin_ + "/pg_ctl -D " + (dir.path() / "data").string() +
                   " -m immediate -w stop >/dev/null 2>&1")
                      .c_str());
      std::filesystem::remove_all(dir.path(), ec);
    }
  }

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
  bool started_ = false;
};

}  // namespace pingpong::testing
