#include "server/store/robot_rows.hpp"

#include "server/api/robot_api.hpp"

namespace pingpong::store {

void bind_robot(SQLite::Statement& st, int index, const std::string& name,
                const api::json& description) {
  st.bind(index, name);
  if (description.is_null()) {
    st.bind(index + 1);
  } else {
    st.bind(index + 1, api::dump_json(description));
  }
}

api::json robot_of_row(const SQLite::Column& name, const SQLite::Column& description) {
  if (!description.isNull()) return api::json::parse(description.getString());
  const std::string n = name.getString();
  if (n == "paper" || n == "wrist") return api::encode_robot(api::named_robot(n));
  return {{"name", n}};
}

}  // namespace pingpong::store
