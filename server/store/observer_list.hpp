// Several match observers as one: each event goes to every observer, in the order added. What
// `pingpong match --db` plays with (the progress line and the store's writer); the server's
// match service may use it for the hub and the store. before_rally: every observer sees the
// same RallyControl, in order (a later one sees what an earlier one set); stop_now: any one.
#pragma once

#include <vector>

#include "engine/match/match.hpp"

namespace pingpong::store {

class ObserverList final : public match::MatchObserver {
 public:
  void add(match::MatchObserver* observer) {
    if (observer != nullptr) observers_.push_back(observer);
  }
  bool empty() const { return observers_.empty(); }

  void on_match_started(const match::MatchConfig& c) override {
    for (auto* o : observers_) o->on_match_started(c);
  }
  void before_rally(int rally, match::RallyControl& control) override {
    for (auto* o : observers_) o->before_rally(rally, control);
  }
  bool stop_now() override {
    bool stop = false;
    for (auto* o : observers_) stop = o->stop_now() || stop;  // every one is asked
    return stop;
  }
  void on_rally_started(int rally, match::Player server) override {
    for (auto* o : observers_) o->on_rally_started(rally, server);
  }
  void on_ball_incoming(const match::BallIncoming& b) override {
    for (auto* o : observers_) o->on_ball_incoming(b);
  }
  void on_strike_planned(const planner::StrikePlan& plan, const match::ShotIntent& intent,
                         const match::StrikePlanInfo& info) override {
    for (auto* o : observers_) o->on_strike_planned(plan, intent, info);
  }
  void on_strike_executed(const match::StrikeExecuted& s) override {
    for (auto* o : observers_) o->on_strike_executed(s);
  }
  void on_ball_landed(const match::BallLanded& l) override {
    for (auto* o : observers_) o->on_ball_landed(l);
  }
  void on_point(const match::PointEvent& p) override {
    for (auto* o : observers_) o->on_point(p);
  }
  void on_game_over(const match::GameOver& g) override {
    for (auto* o : observers_) o->on_game_over(g);
  }
  void on_match_over(const match::MatchSummary& s) override {
    for (auto* o : observers_) o->on_match_over(s);
  }

 private:
  std::vector<match::MatchObserver*> observers_;
};

}  // namespace pingpong::store
