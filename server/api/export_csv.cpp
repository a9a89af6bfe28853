#include "server/api/export_csv.hpp"

#include <functional>

#include "server/api/csv.hpp"
#include "server/api/history_api.hpp"

namespace pingpong::api {

namespace {

using store::MatchRecord;
using store::StrikeRecord;
using store::TrainingBallRecord;

// A column: its header name and how a record writes its field.
template <class R>
struct Column {
  std::string name;
  std::function<void(CsvWriter&, const R&)> write;
};

template <class R>
using Columns = std::vector<Column<R>>;

template <class R>
std::string table(const Columns<R>& columns, const std::vector<R>& rows) {
  CsvWriter w;
  for (const auto& c : columns) w.text(c.name);
  w.end_row();
  for (const R& r : rows) {
    for (const auto& c : columns) c.write(w, r);
    w.end_row();
  }
  return w.str();
}

template <class R>
std::vector<std::string> names(const Columns<R>& columns) {
  std::vector<std::string> out;
  for (const auto& c : columns) out.push_back(c.name);
  return out;
}

// Columns name_x, name_y (…_z) of an array member, or empty fields when it is absent.
template <class R, std::size_t N, class Get>
void add_vector(Columns<R>& cols, const std::string& name, Get get) {
  static const char* const kAxes[] = {"x", "y", "z"};
  for (std::size_t i = 0; i < N; ++i) {
    cols.push_back({name + "_" + kAxes[i], [get, i](CsvWriter& w, const R& r) {
                      const std::optional<std::array<double, N>> v = get(r);
                      if (v) {
                        w.number((*v)[i]);
                      } else {
                        w.empty();
                      }
                    }});
  }
}

template <class R, class Get>
void add_ball(Columns<R>& cols, const std::string& name, Get get) {
  add_vector<R, 3>(cols, name + "_position", [get](const R& r) -> std::optional<store::Xyz> {
    const auto& b = get(r);
    return b ? std::optional(b->position) : std::nullopt;
  });
  add_vector<R, 3>(cols, name + "_velocity", [get](const R& r) -> std::optional<store::Xyz> {
    const auto& b = get(r);
    return b ? std::optional(b->velocity) : std::nullopt;
  });
  add_vector<R, 3>(cols, name + "_spin", [get](const R& r) -> std::optional<store::Xyz> {
    const auto& b = get(r);
    return b ? std::optional(b->spin) : std::nullopt;
  });
}

template <class R, class Get>
void add_estimate_error(Columns<R>& cols, const std::string& name, Get get) {
  const auto part = [get](auto member) {
    return [get, member](CsvWriter& w, const R& r) {
      const auto& e = get(r);
      w.number(e ? (*e).*member : std::nullopt);
    };
  };
  cols.push_back({name + "_position", part(&store::EstimateErrorRecord::position)});
  cols.push_back({name + "_velocity", part(&store::EstimateErrorRecord::velocity)});
  cols.push_back({name + "_spin", part(&store::EstimateErrorRecord::spin)});
}

template <class R>
void add_angles(Columns<R>& cols, const store::Xy R::*member) {
  cols.push_back(
      {"racket_angles_yaw", [member](CsvWriter& w, const R& r) { w.number((r.*member)[0]); }});
  cols.push_back(
      {"racket_angles_pitch", [member](CsvWriter& w, const R& r) { w.number((r.*member)[1]); }});
}

std::optional<store::Xy> some(const store::Xy& v) { return v; }
std::optional<store::Xyz> some(const store::Xyz& v) { return v; }

const Columns<StrikeRecord>& strike_columns() {
  static const Columns<StrikeRecord> cols = [] {
    using K = StrikeRecord;
    Columns<K> c = {
        {"rally", [](CsvWriter& w, const K& k) { w.integer(k.rally); }},
        {"game", [](CsvWriter& w, const K& k) { w.integer(k.game); }},
        {"index", [](CsvWriter& w, const K& k) { w.integer(k.index); }},
        {"serve", [](CsvWriter& w, const K& k) { w.flag(k.serve); }},
    };
    add_ball(
        c, "incoming_observed", [](const K& k) -> const auto& { return k.observed; });
    add_ball(
        c, "incoming_truth", [](const K& k) -> const auto& { return k.truth; });
    c.push_back({"incoming_lead_time", [](CsvWriter& w, const K& k) { w.number(k.lead_time); }});
    add_vector<K, 2>(c, "target", [](const K& k) { return some(k.target); });
    c.push_back({"objectives", [](CsvWriter& w, const K& k) {
                   w.text(encode_objective_records(k.objectives).dump());
                 }});
    c.push_back({"feasible", [](CsvWriter& w, const K& k) { w.flag(k.feasible); }});
    c.push_back({"reason", [](CsvWriter& w, const K& k) { w.text(k.reason); }});
    c.push_back({"time", [](CsvWriter& w, const K& k) { w.number(k.time); }});
    add_vector<K, 3>(c, "racket_velocity", [](const K& k) { return some(k.racket_velocity); });
    add_angles(c, &K::racket_angles);
    add_vector<K, 2>(c, "predicted_landing", [](const K& k) { return k.predicted_landing; });
    add_vector<K, 2>(c, "world_landing", [](const K& k) { return k.world_landing; });
    c.push_back({"error", [](CsvWriter& w, const K& k) { w.number(k.error); }});
    c.push_back({"predicted_error", [](CsvWriter& w, const K& k) { w.number(k.predicted_error); }});
    c.push_back({"cost", [](CsvWriter& w, const K& k) { w.number(k.cost); }});
    c.push_back({"evaluations", [](CsvWriter& w, const K& k) { w.integer(k.evaluations); }});
    c.push_back({"plan_time", [](CsvWriter& w, const K& k) { w.number(k.plan_time); }});
    c.push_back({"replanned", [](CsvWriter& w, const K& k) { w.flag(k.replanned); }});
    c.push_back({"frames", [](CsvWriter& w, const K& k) { w.integer(k.frames); }});
    c.push_back({"plans", [](CsvWriter& w, const K& k) { w.integer(k.plans); }});
    add_estimate_error(
        c, "estimate_error", [](const K& k) -> const auto& { return k.estimate_error; });
    c.push_back({"hit", [](CsvWriter& w, const K& k) { w.flag(k.hit); }});
    c.push_back({"miss", [](CsvWriter& w, const K& k) { w.text(k.miss); }});
    c.push_back({"on_opponent_half", [](CsvWriter& w, const K& k) { w.flag(k.on_opponent_half); }});
    return c;
  }();
  return cols;
}

std::string games_text(const MatchRecord& m) {
  std::string out;
  for (const auto& [r, o] : m.games) {
    out += (out.empty() ? "" : " ") + std::to_string(r) + "-" + std::to_string(o);
  }
  return out;
}

const Columns<MatchRecord>& match_columns() {
  static const Columns<MatchRecord> cols = [] {
    using M = MatchRecord;
    Columns<M> c = {
        {"id", [](CsvWriter& w, const M& m) { w.integer(m.id); }},
        {"status", [](CsvWriter& w, const M& m) { w.text(m.status); }},
        {"strategy", [](CsvWriter& w, const M& m) { w.text(m.strategy); }},
        {"params", [](CsvWriter& w, const M& m) { w.text(m.params); }},
        {"opponent", [](CsvWriter& w, const M& m) { w.text(m.opponent); }},
        {"best_of", [](CsvWriter& w, const M& m) { w.integer(m.best_of); }},
        {"seed", [](CsvWriter& w, const M& m) { w.unsigned_integer(m.seed); }},
        {"pace", [](CsvWriter& w, const M& m) { w.text(m.pace); }},
        {"preset", [](CsvWriter& w, const M& m) { w.text(m.preset); }},
        {"robot", [](CsvWriter& w, const M& m) { w.text(m.robot); }},
        {"sensing", [](CsvWriter& w, const M& m) { w.text(m.sensing); }},
    };
    const auto camera = [](double store::CameraRecord::*member) {
      return [member](CsvWriter& w, const M& m) {
        w.number(m.camera ? std::optional(m.camera.value().*member) : std::nullopt);
      };
    };
    c.push_back({"camera_hz", camera(&store::CameraRecord::hz)});
    c.push_back({"camera_sigma", camera(&store::CameraRecord::sigma)});
    c.push_back({"camera_latency", camera(&store::CameraRecord::latency)});
    c.push_back({"started_at", [](CsvWriter& w, const M& m) { w.text(m.started_at); }});
    c.push_back({"finished_at", [](CsvWriter& w, const M& m) { w.text(m.finished_at); }});
    c.push_back({"winner", [](CsvWriter& w, const M& m) { w.text(m.winner); }});
    c.push_back({"games", [](CsvWriter& w, const M& m) { w.text(games_text(m)); }});
    c.push_back({"score_robot", [](CsvWriter& w, const M& m) { w.integer(m.score.first); }});
    c.push_back({"score_opponent", [](CsvWriter& w, const M& m) { w.integer(m.score.second); }});
    c.push_back({"rallies", [](CsvWriter& w, const M& m) { w.integer(m.rallies); }});
    c.push_back({"robot_strikes", [](CsvWriter& w, const M& m) { w.integer(m.robot_strikes); }});
    c.push_back({"robot_returns_on_table",
                 [](CsvWriter& w, const M& m) { w.integer(m.robot_returns_on_table); }});
    c.push_back(
        {"mean_landing_error", [](CsvWriter& w, const M& m) { w.number(m.mean_landing_error); }});
    const auto loss = [](int store::RobotLossesRecord::*member) {
      return [member](CsvWriter& w, const M& m) {
        if (m.robot_losses) {
          w.integer(m.robot_losses.value().*member);
        } else {
          w.empty();
        }
      };
    };
    c.push_back({"robot_losses_infeasible", loss(&store::RobotLossesRecord::infeasible)});
    c.push_back({"robot_losses_missed", loss(&store::RobotLossesRecord::missed)});
    c.push_back({"robot_losses_out", loss(&store::RobotLossesRecord::out)});
    c.push_back({"robot_losses_net", loss(&store::RobotLossesRecord::net)});
    add_estimate_error(
        c, "median_estimate_error",
        [](const M& m) -> const auto& { return m.median_estimate_error; });
    c.push_back({"median_plans", [](CsvWriter& w, const M& m) { w.number(m.median_plans); }});
    c.push_back({"event_hash", [](CsvWriter& w, const M& m) { w.text(m.event_hash); }});
    return c;
  }();
  return cols;
}

const Columns<TrainingBallRecord>& ball_columns() {
  static const Columns<TrainingBallRecord> cols = [] {
    using B = TrainingBallRecord;
    Columns<B> c = {
        {"index", [](CsvWriter& w, const B& b) { w.integer(b.index); }},
        {"ball", [](CsvWriter& w, const B& b) { w.integer(b.ball); }},
        {"repetition", [](CsvWriter& w, const B& b) { w.integer(b.repetition); }},
        {"time", [](CsvWriter& w, const B& b) { w.number(b.time); }},
        {"fed", [](CsvWriter& w, const B& b) { w.flag(b.fed); }},
    };
    add_vector<B, 2>(c, "aim_bounce_point", [](const B& b) { return some(b.aim_bounce_point); });
    c.push_back({"aim_speed", [](CsvWriter& w, const B& b) { w.number(b.aim_speed); }});
    add_vector<B, 3>(c, "aim_spin", [](const B& b) { return some(b.aim_spin); });
    c.push_back({"feasible", [](CsvWriter& w, const B& b) { w.flag(b.feasible); }});
    c.push_back({"hit", [](CsvWriter& w, const B& b) { w.flag(b.hit); }});
    c.push_back({"returned", [](CsvWriter& w, const B& b) { w.flag(b.returned); }});
    add_vector<B, 2>(c, "target", [](const B& b) { return some(b.target); });
    add_angles(c, &B::racket_angles);
    c.push_back({"frames", [](CsvWriter& w, const B& b) { w.integer(b.frames); }});
    c.push_back({"plans", [](CsvWriter& w, const B& b) { w.integer(b.plans); }});
    add_estimate_error(
        c, "estimate_error", [](const B& b) -> const auto& { return b.estimate_error; });
    add_vector<B, 2>(c, "landing", [](const B& b) { return b.landing; });
    c.push_back({"error", [](CsvWriter& w, const B& b) { w.number(b.error); }});
    c.push_back({"reason", [](CsvWriter& w, const B& b) { w.text(b.reason); }});
    c.push_back({"evaluations", [](CsvWriter& w, const B& b) { w.number(b.evaluations); }});
    return c;
  }();
  return cols;
}

}  // namespace

std::string strikes_csv(const std::vector<StrikeRecord>& strikes) {
  return table(strike_columns(), strikes);
}
std::string matches_csv(const std::vector<MatchRecord>& matches) {
  return table(match_columns(), matches);
}
std::string training_balls_csv(const std::vector<TrainingBallRecord>& balls) {
  return table(ball_columns(), balls);
}

std::vector<std::string> strike_csv_columns() { return names(strike_columns()); }
std::vector<std::string> match_csv_columns() { return names(match_columns()); }
std::vector<std::string> training_ball_csv_columns() { return names(ball_columns()); }

}  // namespace pingpong::api
