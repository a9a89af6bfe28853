// What the servers sharing one PostgreSQL tell each other (issue 20, store_notices.cpp), over
// its LISTEN/NOTIFY: a topic and a body, which the store neither builds nor reads (server/service
// does), with the id of the server that sent it. Plain rows, like the store's others.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace pingpong::store {

struct Notice {
  std::string server;  // the sender's Store::server_id()
  std::string topic;   // no spaces: "event", "settings", "command"
  std::string body;
};

// The other servers' notices, in the order they were sent (a connection of its own).
class NoticeFeed {
 public:
  virtual ~NoticeFeed() = default;
  // The notices that have arrived, oldest first, after waiting up to `timeout` for one (empty
  // when none came); this server's own are skipped. StoreError when the connection is lost:
  // open another feed (what was sent meanwhile is lost; the stored history is not).
  virtual std::vector<Notice> wait(std::chrono::milliseconds timeout) = 0;
};

}  // namespace pingpong::store
