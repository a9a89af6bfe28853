#include "server/http/negotiate.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "server/api/errors.hpp"
#include "server/api/json_util.hpp"

namespace pingpong::http {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// The q of a media range's parameters ("; q=0.5"), 1 without one.
double quality(std::string_view params) {
  while (!params.empty()) {
    const auto semi = params.find(';');
    const auto param = trim(params.substr(0, semi));
    params = semi == std::string_view::npos ? std::string_view{} : params.substr(semi + 1);
    if (param.size() > 2 && (param[0] == 'q' || param[0] == 'Q') && param[1] == '=') {
      const std::string value(param.substr(2));
      char* end = nullptr;
      const double q = std::strtod(value.c_str(), &end);
      return end == value.c_str() ? 1.0 : std::clamp(q, 0.0, 1.0);
    }
  }
  return 1.0;
}

}  // namespace

Format negotiate(const Request& req, const std::map<std::string, std::string>& query) {
  if (const auto it = query.find("format"); it != query.end()) {
    if (it->second == "csv") return Format::kCsv;
    if (it->second == "json") return Format::kJson;
    throw api::FieldError("format", "must be csv or json, got \"" + it->second + "\"");
  }
  const auto accept = req.find(bhttp::field::accept);
  if (accept == req.end() || trim({accept->value().data(), accept->value().size()}).empty()) {
    return Format::kJson;
  }
  std::string_view rest(accept->value().data(), accept->value().size());
  double json = 0.0, csv = 0.0;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const auto range = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const auto semi = range.find(';');
    const std::string type = lower(trim(range.substr(0, semi)));
    const double q = semi == std::string_view::npos ? 1.0 : quality(range.substr(semi + 1));
    if (type == "*/*") {
      json = std::max(json, q);
      csv = std::max(csv, q);
    } else if (type == "application/json" || type == "application/*") {
      json = std::max(json, q);
    } else if (type == "text/csv" || type == "text/*") {
      csv = std::max(csv, q);
    }
  }
  if (json <= 0.0 && csv <= 0.0) {
    throw api::ApiError(406, "Not Acceptable",
                        "this resource is application/json or text/csv (Accept: " +
                            std::string(accept->value()) + ")");
  }
  return csv > json ? Format::kCsv : Format::kJson;
}

std::string attachment(std::string_view filename) {
  return "attachment; filename=\"" + std::string(filename) + "\"";
}

}  // namespace pingpong::http
