// `pingpong serve` as a child process: it starts, prints the dashboard's URL, answers, and on
// SIGTERM stops the running match (marked stopped), closes the database cleanly and exits 0.
#include <signal.h>
#include <sys/wait.h>

#include <SQLiteCpp/SQLiteCpp.h>

#include <chrono>
#include <cstdlib>
#include <regex>
#include <thread>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/http/http_client.hpp"
#include "tests/support/cli_fixture.hpp"

namespace pingpong::testing {
namespace {

using nlohmann::json;

class ServeTest : public CliFixture {
 protected:
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    CliFixture::TearDown();
  }

  // Starts `pingpong serve args…` with its output in files of the test's folder, and `env`
  // (name, value pairs) added to its environment.
  void start(const std::vector<std::string>& args,
             const std::vector<std::pair<std::string, std::string>>& env = {}) {
    out_ = dir_ / "serve.out";
    err_ = dir_ / "serve.err";
    std::vector<std::string> storage = {PINGPONG_BIN, "serve"};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      const int fd_out = open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int fd_err = open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int fd_in = open("/dev/null", O_RDONLY);
      if (fd_out < 0 || fd_err < 0 || fd_in < 0 || dup2(fd_in, 0) < 0 || dup2(fd_out, 1) < 0 ||
          dup2(fd_err, 2) < 0) {
        _exit(126);
      }
      for (const auto& [name, value] : env) setenv(name.c_str(), value.c_str(), 1);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }

  // The URL line, once it is printed (empty after `limit`).
  std::string wait_for_url(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string out = read_file(out_);
      if (out.find('\n') != std::string::npos) return out.substr(0, out.find('\n'));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return {};
  }

  // The exit status (-1: killed or still running after `limit`).
  int wait_exit(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }

  pid_t pid_ = -1;
  fs::path out_, err_;
};

TEST_F(ServeTest, StartsAnswersAndStopsCleanlyOnSigterm) {
  const fs::path db = dir_ / "data" / "server.db";  // the folder is created
  start({"--port", "0", "--db", db.string(), "--web", "", "--threads", "2"});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m,
                               std::regex(R"(dashboard: http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32}))")))
      << line;
  const auto port = static_cast<unsigned short>(std::stoi(m[1].str()));
  const std::string token = m[2].str();

  const auto health = http_request(port, bhttp::verb::get, "/api/health");
  ASSERT_EQ(health.result_int(), 200u) << health.body();
  EXPECT_EQ(json::parse(health.body())["database"], "ok");

  // The printed token is the coach's; a realtime match will still be running at SIGTERM.
  const auto created = http_request(
      port, bhttp::verb::post, "/api/matches",
      R"({"strategy": "corner", "opponent": "beginner", "best_of": 7, "seed": 1, "pace": "realtime"})",
      {{"Authorization", "Bearer " + token}});
  ASSERT_EQ(created.result_int(), 201u) << created.body();
  const auto id = json::parse(created.body())["id"].get<std::int64_t>();
  EXPECT_EQ(http_request(port, bhttp::verb::post, "/api/matches", "{}",
                         {{"Authorization", "Bearer wrong"}})
                .result_int(),
            403u);

  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);

  SQLite::Database check(db.string(), SQLite::OPEN_READONLY);
  EXPECT_EQ(check.execAndGet("PRAGMA integrity_check").getString(), "ok");
  SQLite::Statement status(check, "SELECT status FROM matches WHERE id = ?");
  status.bind(1, static_cast<std::int64_t>(id));
  ASSERT_TRUE(status.executeStep());
  EXPECT_EQ(status.getColumn(0).getString(), "stopped");
  EXPECT_FALSE(fs::exists(db.string() + "-wal") && fs::file_size(db.string() + "-wal") > 0)
      << "the WAL was not checkpointed: the database was not closed cleanly";
}

TEST_F(ServeTest, RefusesAPortInUseAndBadArguments) {
  start({"--port", "0", "--db", (dir_ / "a.db").string(), "--web", "", "--coach-token", "a-coach-token-of-24ch"});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  EXPECT_NE(line.find("?token=a-coach-token-of-24ch"), std::string::npos) << line;
  const std::string port = line.substr(line.rfind(':') + 1, line.find('/', line.rfind(':')) -
                                                                line.rfind(':') - 1);
  const Result taken = run({"serve", "--port", port, "--db", (dir_ / "b.db").string(), "--web", ""});
  EXPECT_EQ(taken.exit_code, 1);
  EXPECT_NE(taken.err.find("cannot listen"), std::string::npos) << taken.err;
  const Result bad_host = run({"serve", "--host", "localhost:1", "--db", (dir_ / "c.db").string()});
  EXPECT_EQ(bad_host.exit_code, 2);
  EXPECT_NE(bad_host.err.find("host"), std::string::npos) << bad_host.err;
  // A guessable token is refused: at least 16 characters.
  const Result short_token =
      run({"serve", "--db", (dir_ / "d.db").string(), "--coach-token", "tok"});
  EXPECT_EQ(short_token.exit_code, 2);
  EXPECT_NE(short_token.err.find("coach-token: must be 16"), std::string::npos) << short_token.err;
  ASSERT_EQ(kill(pid_, SIGINT), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);
}

TEST_F(ServeTest, TakesTheCoachTokenFromTheEnvironment) {
  start({"--port", "0", "--db", (dir_ / "e.db").string(), "--web", ""},
        {{"PINGPONG_COACH_TOKEN", "token-from-the-environment"}});
  const std::string line = wait_for_url(std::chrono::seconds(30));
  ASSERT_FALSE(line.empty()) << read_file(err_);
  EXPECT_NE(line.find("?token=token-from-the-environment"), std::string::npos) << line;
  ASSERT_EQ(kill(pid_, SIGTERM), 0);
  EXPECT_EQ(wait_exit(std::chrono::seconds(30)), 0) << read_file(err_);
}

}  // namespace
}  // namespace pingpong::testing
