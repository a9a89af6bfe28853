#include "server/store/eyes_rows.hpp"

#include <cmath>

#include "server/api/sensing_api.hpp"

namespace pingpong::store {

namespace {

void bind_real(SQLite::Statement& st, int index, double v) {
  if (std::isfinite(v)) {
    st.bind(index, v);
  } else {
    st.bind(index);
  }
}

}  // namespace

void bind_sensing(SQLite::Statement& st, int index, const std::string& sensing,
                  const api::json& camera) {
  st.bind(index, sensing);
  if (camera.is_null()) {
    st.bind(index + 1);
  } else {
    st.bind(index + 1, api::dump_json(camera));
  }
}

void bind_estimate_error(SQLite::Statement& st, int index,
                         const std::optional<match::EstimateError>& error) {
  if (!error) {
    for (int i = 0; i < 3; ++i) st.bind(index + i);
    return;
  }
  bind_real(st, index, error->position);
  bind_real(st, index + 1, error->velocity);
  bind_real(st, index + 2, error->spin);
}

void bind_robot_losses(SQLite::Statement& st, int index, const match::RobotLosses& losses) {
  st.bind(index, losses.infeasible);
  st.bind(index + 1, losses.missed);
  st.bind(index + 2, losses.out);
  st.bind(index + 3, losses.net);
}

api::json camera_of_row(const SQLite::Column& camera) {
  return camera.isNull() ? api::json(nullptr) : api::json::parse(camera.getString());
}

api::json estimate_error_of_row(const SQLite::Column& position, const SQLite::Column& velocity,
                                const SQLite::Column& spin) {
  if (position.isNull()) return nullptr;
  const auto real = [](const SQLite::Column& c) {
    return c.isNull() ? api::json(nullptr) : api::json(c.getDouble());
  };
  return {{"position", real(position)}, {"velocity", real(velocity)}, {"spin", real(spin)}};
}

api::json robot_losses_of_row(const SQLite::Column& infeasible, const SQLite::Column& missed,
                              const SQLite::Column& out, const SQLite::Column& net) {
  if (infeasible.isNull()) return nullptr;
  return api::encode_robot_losses(
      {infeasible.getInt(), missed.getInt(), out.getInt(), net.getInt()});
}

}  // namespace pingpong::store
