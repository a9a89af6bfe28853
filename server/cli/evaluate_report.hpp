// The report of `pingpong evaluate` (evaluate.hpp): each cell's matches aggregated, in the
// order they were indexed, into win rate with its 95 % Wilson score interval, points won,
// rally strikes on the table and the median placement error; printed as a table or as JSON.
// Nothing here depends on wall time or on the number of threads, so the same spec gives the
// same report byte for byte.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "server/api/json_util.hpp"
#include "server/cli/evaluate.hpp"

namespace pingpong::cli {

// The Wilson score interval of `successes` of `trials` (≥ 1) at z (1.96: 95 %), within [0, 1].
struct Interval {
  double low = 0.0, high = 1.0;
};
Interval wilson_interval(int successes, int trials, double z = 1.959963984540054);

struct CellReport {
  std::string strategy, opponent, robot;
  int matches = 0;
  int wins = 0;            // matches the robot won
  double win_rate = 0.0;   // wins / matches
  Interval win_rate_ci95;  // Wilson, 95 %
  int robot_points = 0, opponent_points = 0;
  double points_won = 0.0;     // robot_points / all points (0 without points)
  int robot_strikes = 0;       // the robot's executed rally strikes (serves not counted)
  int returns_on_table = 0;    // of them, landed on the opponent's half
  double on_table_rate = 0.0;  // returns_on_table / robot_strikes (0 without strikes)
  int landed_strikes = 0;      // the robot's strikes that landed (anywhere)
  // The median over every landed strike of the cell's matches of |landing − target| [m];
  // empty without one.
  std::optional<double> median_placement_error;
};

std::vector<CellReport> aggregate(const EvaluateSpec& spec, const EvaluateRun& run);

// {"seed", "matches_per_cell", "best_of", "preset", "sensing", "camera", "strategies",
//  "opponents", "robots", "cells": [{"strategy", "opponent", "robot", "matches", "wins",
//  "win_rate", "win_rate_ci95": [low, high], "robot_points", "opponent_points", "points_won",
//  "robot_strikes", "returns_on_table", "on_table_rate", "landed_strikes",
//  "median_placement_error" (m, null without a landed strike), "match_seeds": [first, last],
//  "matches_detail": [{"seed", "winner", "games", "robot_points", "opponent_points",
//  "event_hash"} …]}, …]}. With a store, each match's "match_id" too (the store's ids follow
//  the order the workers started the matches in, so they vary with --threads).
api::json report_json(const EvaluateSpec& spec, const EvaluateRun& run,
                      const std::vector<CellReport>& cells, bool with_ids);

// The human table: header lines (what was played; `sensing` describes the sensing), then the
// columns' names and one row a cell (percentages with one decimal, the median placement error
// in mm, "-" without a landed strike).
std::string report_table(const EvaluateSpec& spec, const std::vector<CellReport>& cells,
                         const std::string& sensing);

}  // namespace pingpong::cli
