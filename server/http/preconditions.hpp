// Conditional requests on the settings (RFC 9110 §13, issue 18): If-Match on a PUT (412 when it
// fails, so that two coaches cannot overwrite each other's change unseen) and If-None-Match on a
// GET (304). The entity tags are service::etag_of's, always strong.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/types.hpp"

namespace pingpong::http {

// A field value of If-Match / If-None-Match: "*" or a list of entity tags (`"x"`, `W/"x"`).
struct EntityTagList {
  bool any = false;                                // "*"
  std::vector<std::string> tags;                   // as sent, quotes and W/ included
  bool strong_match(std::string_view etag) const;  // §8.8.3.2 strong comparison: no W/ at all
  bool weak_match(std::string_view etag) const;    // weak comparison: W/ ignored
};

// The list of every `field` line of the request joined (a list field may be split over lines);
// nullopt when the request has none. Elements that are not entity tags are dropped, so a value
// with none left matches nothing (an If-Match then fails, as it must).
std::optional<EntityTagList> entity_tags(const Request& req, bhttp::field field);

// Thrown by if_match() when the request's If-Match does not match: 412 problem+json with the
// current ETag (header and "etag" member).
class PreconditionFailed : public std::runtime_error {
 public:
  explicit PreconditionFailed(std::string current_etag)
      : std::runtime_error(
            "the settings have changed since they were read (If-Match does not "
            "match): read them again, then change them"),
        etag_(std::move(current_etag)) {}
  const std::string& etag() const { return etag_; }

 private:
  std::string etag_;
};

// Throws PreconditionFailed when `req` has an If-Match that `current_etag` does not pass ("*"
// passes: the settings always exist). No If-Match: the change goes on unconditionally.
void if_match(const Request& req, const std::string& current_etag);

// True when a GET / HEAD's If-None-Match names `current_etag` (or is "*"): answer 304.
bool not_modified(const Request& req, std::string_view current_etag);

}  // namespace pingpong::http
