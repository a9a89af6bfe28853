// build/bin/pingpong: the command-line program. Wiring only: each sub-command reads its
// input, calls the api/ layer, prints the answer.
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>

#include "server/api/json_util.hpp"
#include "server/api/plan_api.hpp"
#include "server/api/simulate_api.hpp"

namespace {

constexpr int kExitBadInput = 2;

// Reads a whole file, or standard input for "" or "-".
bool read_input(const std::string& path, std::string* text, std::string* error) {
  if (path.empty() || path == "-") {
    *text = std::string(std::istreambuf_iterator<char>(std::cin), {});
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

int run_simulate(const std::string& path) {
  using namespace pingpong::api;
  std::string text, error;
  if (!read_input(path, &text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitBadInput;
  }
  try {
    const auto request = decode_simulate(parse_json(text));
    std::cout << dump17(pingpong::api::run_simulate(request)) << "\n";
    return 0;
  } catch (const FieldError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
}

int run_plan(const std::string& path, bool jsonl) {
  using namespace pingpong::api;
  std::string text, error;
  if (!read_input(path, &text, &error)) {
    std::cerr << "error: " << error << "\n";
    return kExitBadInput;
  }
  if (!jsonl) {
    try {
      const auto job = decode_plan(parse_json(text));
      std::cout << dump17(pingpong::api::run_plan(job)) << "\n";
      return 0;
    } catch (const FieldError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  // One request per line, one answer per line, in order; a bad line answers with its error.
  std::istringstream lines(text);
  std::string line;
  long number = 0;
  while (std::getline(lines, line)) {
    ++number;
    try {
      const auto job = decode_plan(parse_json(line, "line " + std::to_string(number)));
      std::cout << dump17(pingpong::api::run_plan(job)) << "\n";
    } catch (const FieldError& e) {
      std::cout << dump17(json{{"error", e.what()}, {"field", e.field()}}) << "\n";
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pingpong: strike planner and match server for a 3-DOF ping-pong robot"};
  app.require_subcommand(1);

  std::string simulate_input;
  auto* simulate = app.add_subcommand(
      "simulate", "Fly one ball (JSON request from FILE or standard input) and print its states "
                  "and events as JSON");
  simulate->add_option("file", simulate_input, "request file ('-' or absent: standard input)");

  std::string plan_input;
  bool plan_jsonl = false;
  auto* plan = app.add_subcommand(
      "plan", "Plan one strike (JSON request from FILE or standard input) and print the plan");
  plan->add_option("file", plan_input, "request file ('-' or absent: standard input)");
  plan->add_flag("--jsonl", plan_jsonl, "one request per line in, one answer per line out");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*simulate) return run_simulate(simulate_input);
    if (*plan) return run_plan(plan_input, plan_jsonl);
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
