// The store's settings: the strategies' configurations and the coach's objectives, versioned
// rows of which the latest wins.
#include "server/store/columns.hpp"
#include "server/store/store_impl.hpp"

namespace pingpong::store {

void Store::put_strategy_config(const std::string& strategy, const Json& params) {
  const std::string at = impl_->now();
  impl_->writer_.call([this, &strategy, &params, &at](database::Connection& db) {
    auto& st = impl_->writer_.stmt(
        db, "INSERT INTO strategy_configs (strategy, params, created_at) VALUES (?, ?, ?)");
    st.bind(1, strategy);
    st.bind(2, blob_text(params));
    st.bind(3, at);
    st.exec();
  });
}

std::optional<Json> Store::strategy_config(const std::string& strategy) const {
  auto db = impl_->reader();
  database::Statement q(*db,
                        "SELECT params FROM strategy_configs WHERE strategy = ? "
                        "ORDER BY id DESC LIMIT 1");
  q.bind(1, strategy);
  if (!q.step()) return std::nullopt;
  return parse_stored(q.column(0).as_text());
}

std::map<std::string, Json> Store::strategy_configs() const {
  auto db = impl_->reader();
  database::Statement q(*db,
                        "SELECT c.strategy, c.params FROM strategy_configs c "
                        "WHERE c.id = (SELECT max(id) FROM strategy_configs d "
                        "WHERE d.strategy = c.strategy)");
  std::map<std::string, Json> out;
  while (q.step()) out[q.column(0).as_text()] = parse_stored(q.column(1).as_text());
  return out;
}

ObjectivesRecord Store::put_objectives(const std::vector<ObjectiveRecord>& objectives) {
  const std::string at = impl_->now();
  impl_->writer_.call([this, &objectives, &at](database::Connection& db) {
    auto& st =
        impl_->writer_.stmt(db, "INSERT INTO objectives (objectives, updated_at) VALUES (?, ?)");
    st.bind(1, objectives_text(objectives));
    st.bind(2, at);
    st.exec();
  });
  return {objectives, at};
}

ObjectivesRecord Store::objectives() const {
  auto db = impl_->reader();
  database::Statement q(*db,
                        "SELECT objectives, updated_at FROM objectives ORDER BY id DESC LIMIT 1");
  if (!q.step()) return {};
  return {objectives_of(q.column(0).as_text()), q.column(1).as_text()};
}

}  // namespace pingpong::store
