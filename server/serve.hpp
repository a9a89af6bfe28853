// `pingpong serve`: the REST/WebSocket server and the dashboard on one port.
#pragma once

#include <string>

namespace pingpong {

struct ServeArgs {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  unsigned short port = 8080;      // 0: any free port (the URL printed says which)
  std::string db = "data/pingpong.db";
  std::string web = "web/";        // "" : no static files
  int threads = 0;                 // I/O threads; 0: the hardware's threads (at least 2)
  std::string coach_token;         // "": a random one, printed in the dashboard URL
  int plan_threads = 0;            // a pool for POST /api/plan and /api/simulate; 0: none (the
                                   // I/O threads plan; docs/server.md says why)
};

// Opens the store (creating its folder), builds the settings, services, hub and AppContext,
// serves until SIGINT or SIGTERM, then stops accepting, stops the running matches (marked
// stopped), closes the store and answers 0. Prints "dashboard: http://HOST:PORT/?token=TOKEN"
// on standard output once listening; logs on standard error. 1 when it cannot start.
int run_serve(const ServeArgs& args);

}  // namespace pingpong
