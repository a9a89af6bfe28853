#include "server/api/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace pingpong::api {

std::string csv_field(std::string_view text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return std::string(text);
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (const char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
  return out;
}

void CsvWriter::separate() {
  if (row_started_) out_.push_back(',');
  row_started_ = true;
}

CsvWriter& CsvWriter::text(std::string_view value) {
  separate();
  out_ += csv_field(value);
  return *this;
}

CsvWriter& CsvWriter::text(const std::optional<std::string>& value) {
  return value ? text(*value) : empty();
}

CsvWriter& CsvWriter::number(double value) {
  if (!std::isfinite(value)) return empty();
  // The shortest form that reads back to the same double, as the JSON answers print it.
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  separate();
  out_.append(buf, r.ptr);
  return *this;
}

CsvWriter& CsvWriter::number(const std::optional<double>& value) {
  return value ? number(*value) : empty();
}

CsvWriter& CsvWriter::integer(std::int64_t value) {
  separate();
  out_ += std::to_string(value);
  return *this;
}

CsvWriter& CsvWriter::unsigned_integer(std::uint64_t value) {
  separate();
  out_ += std::to_string(value);
  return *this;
}

CsvWriter& CsvWriter::flag(bool value) {
  separate();
  out_ += value ? "true" : "false";
  return *this;
}

CsvWriter& CsvWriter::flag(const std::optional<bool>& value) {
  return value ? flag(*value) : empty();
}

CsvWriter& CsvWriter::empty() {
  separate();
  return *this;
}

void CsvWriter::end_row() {
  out_ += "\r\n";
  row_started_ = false;
}

}  // namespace pingpong::api
