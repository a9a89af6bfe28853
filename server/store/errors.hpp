// The store's own errors (issue 18): the store knows nothing of HTTP; server/api/history_api.hpp
// maps NotFound to 404 and BadQuery to 400 naming the field (problem+json), as the REST layer did
// when the store threw the API's errors itself.
#pragma once

#include <stdexcept>
#include <string>

namespace pingpong::store {

// The file cannot be opened, is not a database, is newer than the program, a migration failed,
// or a write failed (flush()). The message says which file and why.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The database cannot be reached for now, and a retry may succeed: PostgreSQL's connection was
// lost (a write's, even during its COMMIT), a new one cannot be made, or an outage has outlasted
// outage_wait. The REST layer answers it 503 with Retry-After; any other StoreError (a failed
// statement, a file that cannot be opened, an insert without its id) is the server's 500.
class StoreUnavailable : public StoreError {
 public:
  using StoreError::StoreError;
};

// A write whose connection was lost under it 3 times (writer_thread.cpp): it reached the
// database each time, and was given up.
class ConnectionLostTooOften : public StoreUnavailable {
 public:
  using StoreUnavailable::StoreUnavailable;
};

// PostgreSQL: a write for a match this server no longer owns: its lease expired (it stalled) and
// another server marked the match aborted. The match ends here; nothing more is written for it.
class MatchFenced : public StoreError {
 public:
  using StoreError::StoreError;
};

// No such row ("no match 7", "no training session 3").
class NotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A query the store refuses: `field` names the member at fault ("page_size", "result"), `reason`
// says why.
class BadQuery : public std::invalid_argument {
 public:
  BadQuery(std::string field, std::string reason)
      : std::invalid_argument(field + ": " + reason),
        field_(std::move(field)),
        reason_(std::move(reason)) {}
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string field_;
  std::string reason_;
};

// A page_token that is not one of this list's.
class BadPageToken : public BadQuery {
 public:
  BadPageToken()
      : BadQuery("page_token",
                 "is not a page token of this list (use the previous answer's next_page_token)") {}
};

}  // namespace pingpong::store
