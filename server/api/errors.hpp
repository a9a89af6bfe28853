// Errors a request handler may throw besides FieldError (400): each becomes an
// application/problem+json answer (RFC 9457) with its status. Shared by REST and WebSocket.
#pragma once

#include <stdexcept>
#include <string>

namespace pingpong::api {

class ApiError : public std::runtime_error {
 public:
  // `status`: the HTTP status (404, 409, …); `title`: a short summary ("Not Found");
  // `detail`: why; `field`: the request member at fault, or empty.
  ApiError(int status, std::string title, std::string detail, std::string field = {})
      : std::runtime_error(detail), status_(status), title_(std::move(title)),
        field_(std::move(field)) {}
  int status() const { return status_; }
  const std::string& title() const { return title_; }
  const std::string& field() const { return field_; }

 private:
  int status_;
  std::string title_;
  std::string field_;
};

inline ApiError not_found(std::string detail) { return {404, "Not Found", std::move(detail)}; }
inline ApiError conflict(std::string detail) { return {409, "Conflict", std::move(detail)}; }

}  // namespace pingpong::api
