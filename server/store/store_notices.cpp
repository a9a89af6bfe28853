// The servers' notices (notices.hpp) on PostgreSQL: NOTIFY on the channel "pingpong" with the
// payload "<server> <topic> <body>", sent on the writer connection after the writes queued
// before it (a notice about a rally follows its commit), those queued one after another in one
// statement (WriterThread::post_batched), and a Listener (database/postgres.hpp) per feed. SQLite
// has one server: nothing is sent and there is no feed.
#include <stdexcept>

#include "server/store/store_impl.hpp"
#ifdef PINGPONG_HAVE_POSTGRES
#include "server/store/database/postgres.hpp"
#endif

namespace pingpong::store {

namespace {

constexpr const char* kChannel = "pingpong";

#ifdef PINGPONG_HAVE_POSTGRES
class PostgresFeed final : public NoticeFeed {
 public:
  PostgresFeed(std::unique_ptr<database::Listener> listener, std::string self)
      : listener_(std::move(listener)), self_(std::move(self)) {}
  std::vector<Notice> wait(std::chrono::milliseconds timeout) override {
    std::vector<std::string> payloads;
    try {
      payloads = listener_->wait(timeout);
    } catch (const database::Error& e) {
      throw StoreError(std::string("notices: ") + e.what());
    }
    std::vector<Notice> out;
    for (const std::string& p : payloads) {
      const auto a = p.find(' ');
      if (a == std::string::npos) continue;  // not ours: ignored
      const auto b = p.find(' ', a + 1);
      Notice n;
      n.server = p.substr(0, a);
      if (n.server == self_) continue;
      n.topic = p.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
      if (b != std::string::npos) n.body = p.substr(b + 1);
      out.push_back(std::move(n));
    }
    return out;
  }

 private:
  std::unique_ptr<database::Listener> listener_;
  std::string self_;
};
#endif

}  // namespace

bool Store::shared() const { return impl_->postgres_; }

std::string Store::Impl::notice_text(const std::string& topic, const std::string& body) const {
  if (topic.empty() || topic.find(' ') != std::string::npos) {
    throw std::invalid_argument("a notice's topic is one word: \"" + topic + "\"");
  }
  if (body.size() > kMaxNoticeBody) {
    throw std::invalid_argument("a notice's body is at most " + std::to_string(kMaxNoticeBody) +
                                " bytes, got " + std::to_string(body.size()));
  }
  return server_id_ + " " + topic + " " + body;
}

void Store::Impl::notify(database::Connection& db, const std::vector<std::string>& payloads) {
  std::string sql = "SELECT pg_notify(?, ?)";
  for (std::size_t i = 1; i < payloads.size(); ++i) sql += ", pg_notify(?, ?)";
  auto& st = writer_.stmt(db, sql);
  int at = 1;
  for (const std::string& p : payloads) {
    st.bind(at++, std::string(kChannel));
    st.bind(at++, p);
  }
  st.step();
  st.reset();
}

void Store::send_notice(const std::string& topic, const std::string& body) {
  std::string text = impl_->notice_text(topic, body);
  if (!impl_->postgres_) return;
  // Batched: the notices queued one after another go in one statement (one round trip, one
  // transaction: delivered together, in order, at its end). A repeat (a replay after a lost
  // connection) is dropped by its receivers (peer_feed.cpp: by seq).
  static const char kNotices = 0;
  impl_->writer_.post_batched(
      &kNotices, std::move(text),
      [this](database::Connection& db, const std::vector<std::string>& payloads) {
        impl_->notify(db, payloads);
      });
}

std::unique_ptr<NoticeFeed> Store::notice_feed() const {
  if (!impl_->postgres_) return nullptr;
#ifdef PINGPONG_HAVE_POSTGRES
  try {
    return std::make_unique<PostgresFeed>(
        database::listen_postgres(impl_->file_.string(), kChannel), impl_->server_id_);
  } catch (const database::Error& e) {
    throw StoreError(e.what());
  }
#else
  return nullptr;
#endif
}

void Store::on_leases_expired(std::function<void(const std::vector<std::int64_t>&)> callback) {
  std::vector<std::int64_t> at_open;
  {
    std::lock_guard lock(impl_->expired_mutex_);
    impl_->on_expired_ = std::move(callback);
    at_open.swap(impl_->expired_at_open_);
    if (!impl_->on_expired_) return;
  }
  if (!at_open.empty()) impl_->on_expired_(at_open);
}

}  // namespace pingpong::store
