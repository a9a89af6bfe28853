// The command line's inputs shared by its sub-commands (server/main.cpp's `match`, `train` and
// `evaluate`): files or standard input, opponents, robots and strategies named on the command
// line, and the --db store. Each bad input is an api::FieldError naming the field.
#pragma once

#include <memory>
#include <string>

#include "engine/match/match.hpp"
#include "engine/match/opponent.hpp"
#include "server/api/json_util.hpp"
#include "server/api/robot_api.hpp"
#include "server/store/store.hpp"
#include "strategies/strategy.hpp"

namespace pingpong::cli {

// Reads a whole file, or standard input for "" or "-"; false with *error set when it cannot.
bool read_input(const std::string& path, std::string* text, std::string* error);

// "beginner", "intermediate", "advanced", or a JSON profile file (FieldError "opponent…").
match::OpponentProfile load_opponent(const std::string& arg);

// "paper", "wrist", or a JSON robot description file, docs/robot.md (FieldError "robot…").
api::RobotChoice load_robot(const std::string& arg);

// The strategy named on the command line, with its parameters (JSON object text, "" for the
// defaults) validated by service::make_strategy: the server's own, so both play the same
// strategies. FieldError "strategy", "params" or "params.<field>".
std::unique_ptr<strategies::Strategy> make_strategy(const std::string& name,
                                                    const std::string& params_text);

// The strategy's parameters as the store keeps them: every parameter, defaults filled in. Call
// it after make_strategy has accepted the same name and text: it cannot fail then.
api::json stored_params(const std::string& name, const std::string& params_text);

// What the store keeps of a match `pingpong match` or `evaluate` plays with `config` (its seed,
// opponent and sensing), the strategy `strategy` with its parameters' text (accepted by
// make_strategy) and `robot`, best of `best_of` with the planner `preset`, at the fast pace.
store::MatchInfo match_info(const match::MatchConfig& config, const std::string& strategy,
                            const std::string& params_text, const api::RobotChoice& robot,
                            int best_of, const std::string& preset);

// `--db FILE` opened for writing; nullptr after printing `error: db: <why>` on standard error
// (the caller exits with its bad-input status).
std::unique_ptr<store::Store> open_db(const std::string& path);

}  // namespace pingpong::cli
