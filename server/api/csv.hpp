// A CSV writer (RFC 4180): fields separated by commas, records ended by CRLF; a field holding a
// comma, a double quote, CR or LF (or a leading or trailing space) is enclosed in double quotes
// with each double quote doubled. A missing value (nullopt) is an empty field; numbers are
// written with 17 significant digits (they read back to the same double), booleans as
// true / false.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace pingpong::api {

// One field as RFC 4180 writes it: quoted only when it must be.
std::string csv_field(std::string_view text);

class CsvWriter {
 public:
  CsvWriter& text(std::string_view value);
  CsvWriter& text(const std::string& value) { return text(std::string_view(value)); }
  CsvWriter& text(const char* value) { return text(std::string_view(value)); }
  CsvWriter& text(const std::optional<std::string>& value);
  CsvWriter& number(double value);  // a NaN or infinity as an empty field
  CsvWriter& number(const std::optional<double>& value);
  CsvWriter& integer(std::int64_t value);
  CsvWriter& unsigned_integer(std::uint64_t value);
  CsvWriter& flag(bool value);
  CsvWriter& flag(const std::optional<bool>& value);
  CsvWriter& empty();  // a missing value
  // Ends the record (CRLF).
  void end_row();

  // Everything written so far; the last record is ended (end_row) by the caller.
  const std::string& str() const { return out_; }

 private:
  void separate();
  std::string out_;
  bool row_started_ = false;
};

}  // namespace pingpong::api
