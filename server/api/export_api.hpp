// The exports' JSON (issue 18): the store's typed rows (server/store/rows.hpp) as docs/api.md
// names them. A strike is the Rally's Strike with its rally's "rally" (index) and "game" first;
// a training ball is the TrainingSession's ball with its "evaluations".
#pragma once

#include "server/api/json_util.hpp"
#include "server/store/rows.hpp"

namespace pingpong::api {

json encode_strike_record(const store::StrikeRecord& strike);
// {"strikes": [Strike with rally and game, …], "next_page_token": string | null}
json encode_strike_page(const store::StrikePage& page);

json encode_training_ball(const store::TrainingBallRecord& ball);
// {"balls": [TrainingBall, …], "next_page_token": string | null}
json encode_training_ball_page(const store::TrainingBallPage& page);

// Members of the stored rows that both encodings share.
json encode_objective_records(const std::vector<store::ObjectiveRecord>& objectives);

}  // namespace pingpong::api
