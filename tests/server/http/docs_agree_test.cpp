// docs/api.md, the OpenAPI and AsyncAPI documents and the dashboard agree (issue 18): the page's
// endpoint table lists exactly the OpenAPI operations; its WebSocket section names every message
// of the AsyncAPI document and its event table exactly the match events; every /api path the
// dashboard's scripts call is an OpenAPI path, every WebSocket message it sends a client message
// of the AsyncAPI document and every message type it handles one the server sends. Read from the
// files themselves, so that a route, a message or a call added on one side and not the others
// fails here. (That the answers match the documents is tests/e2e/contract.mjs's.)
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "server/api/event_api.hpp"
#include "server/api/json_util.hpp"
#include "server/http/router.hpp"

namespace pingpong::testing {
namespace {

using json = api::json;
namespace fs = std::filesystem;

const fs::path kSource = PINGPONG_SOURCE_DIR;

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// docs/api.md from `heading` up to the next heading of the same level.
std::string section(const std::string& page, const std::string& heading) {
  const auto begin = page.find("\n" + heading + "\n");
  EXPECT_NE(begin, std::string::npos) << "docs/api.md has no \"" << heading << "\"";
  if (begin == std::string::npos) return {};
  const auto level = heading.substr(0, heading.find(' ') + 1);  // "## "
  const auto end = page.find("\n" + level, begin + heading.size() + 1);
  return page.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

std::set<std::string> matches(const std::string& text, const std::regex& re, int group = 1) {
  std::set<std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
    out.insert((*it)[group].str());
  }
  return out;
}

std::set<std::string> openapi_operations() {
  std::set<std::string> out;
  for (const auto& [path, ops] : http::openapi_document()["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      for (char& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      out.insert(m + " " + path);
    }
  }
  return out;
}

// The AsyncAPI messages of one operation (receiveClientMessage, sendServerMessage).
std::set<std::string> asyncapi_messages(const std::string& operation) {
  std::set<std::string> out;
  for (const json& m : http::asyncapi_document()["operations"][operation]["messages"]) {
    const std::string ref = m["$ref"];
    out.insert(ref.substr(ref.rfind('/') + 1));
  }
  return out;
}

// Every dashboard script's text, concatenated.
std::string dashboard_scripts() {
  std::string all;
  for (const auto& entry : fs::recursive_directory_iterator(kSource / "web")) {
    if (entry.is_regular_file() && entry.path().extension() == ".js") {
      all += read(entry.path());
      all += "\n";
    }
  }
  return all;
}

TEST(DocsAgree, TheEndpointTableListsExactlyTheOpenApiOperations) {
  const std::string endpoints = section(read(kSource / "docs/api.md"), "## Endpoints");
  const std::set<std::string> documented =
      matches(endpoints, std::regex(R"(\n\| `((GET|POST|PUT|DELETE|PATCH) /[^`]*)` \|)"));
  EXPECT_GE(documented.size(), 20u);
  EXPECT_EQ(documented, openapi_operations());
}

TEST(DocsAgree, TheWebSocketSectionNamesEveryAsyncApiMessage) {
  const std::string ws = section(read(kSource / "docs/api.md"), "## WebSocket `/ws`");
  // The event table: exactly the match events.
  const std::set<std::string> table = matches(ws, std::regex(R"(\n\| `([a-z_]+)` \|)"));
  std::set<std::string> events;
  for (const auto t : api::kEventTypes) events.insert(std::string(t));
  EXPECT_EQ(table, events);
  // The client's messages and the server's answers, as the page writes them.
  const std::set<std::string> written = matches(ws, std::regex(R"x("type":\s+"([a-z_]+)")x"));
  for (const std::string& m : asyncapi_messages("receiveClientMessage")) {
    EXPECT_TRUE(written.contains(m)) << "docs/api.md does not show the client message " << m;
  }
  std::set<std::string> sent = asyncapi_messages("sendServerMessage");
  for (const std::string& m : sent) {
    EXPECT_TRUE(written.contains(m) || table.contains(m))
        << "docs/api.md does not show the server message " << m;
  }
  for (const std::string& m : written) {
    EXPECT_TRUE(sent.contains(m) || asyncapi_messages("receiveClientMessage").contains(m))
        << "docs/api.md shows a message type the AsyncAPI document has not: " << m;
  }
}

TEST(DocsAgree, TheDashboardCallsOnlyDocumentedPaths) {
  const std::string scripts = dashboard_scripts();
  std::set<std::string> paths;
  for (const auto& [path, ops] : http::openapi_document()["paths"].items()) paths.insert(path);
  // '/api/…' and `/api/…${x}…` literals, up to the query; a ${…} is a path parameter.
  const std::set<std::string> called = matches(scripts, std::regex(R"(['`](/api/[^'`?\s]*))"));
  ASSERT_GE(called.size(), 10u) << "the dashboard's calls were not found";
  for (std::string p : called) {
    const std::string literal = p;
    p = std::regex_replace(p, std::regex(R"(\$\{[^}]*\})"), "{x}");
    bool found = false;
    for (const std::string& documented : paths) {
      const std::string shape = std::regex_replace(documented, std::regex(R"(\{[^}]*\})"), "{x}");
      if (shape == p) found = true;
    }
    EXPECT_TRUE(found) << "the dashboard calls " << literal << ", which no OpenAPI path is";
  }
}

TEST(DocsAgree, TheDashboardSpeaksTheAsyncApiMessages) {
  const std::string scripts = dashboard_scripts();
  const std::set<std::string> client = asyncapi_messages("receiveClientMessage");
  const std::set<std::string> server = asyncapi_messages("sendServerMessage");
  // What it sends: {type: 'subscribe', …} and requestAck('set_objectives', …).
  std::set<std::string> sends = matches(scripts, std::regex(R"(type: '([a-z_]+)', match)"));
  for (const auto& s : matches(scripts, std::regex(R"(requestAck\('([a-z_]+)')"))) sends.insert(s);
  EXPECT_EQ(sends, client);
  // What it handles: msg.type === '…', ev.type === '…' and the scene's case '…'.
  std::set<std::string> handles = matches(scripts, std::regex(R"([a-z]+\.type === '([a-z_]+)')"));
  for (const auto& s : matches(scripts, std::regex(R"(case '([a-z_]+)':)"))) handles.insert(s);
  ASSERT_GE(handles.size(), 10u);
  for (const std::string& h : handles) {
    EXPECT_TRUE(server.contains(h)) << "the dashboard handles \"" << h
                                    << "\", which the server never sends";
  }
}

}  // namespace
}  // namespace pingpong::testing
