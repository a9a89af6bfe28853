// A tiny RFC 4180 reader for the tests: records ended by CRLF (or LF), fields separated by
// commas, a quoted field may hold commas, CR, LF and doubled quotes. Returns nullopt for text
// that is not CSV (a quote inside an unquoted field, an unterminated quoted field, text after a
// closing quote). So the exports are checked by a reader that is not the writer.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pingpong::testing {

using CsvRecords = std::vector<std::vector<std::string>>;

inline std::optional<CsvRecords> read_csv(std::string_view text) {
  CsvRecords records;
  std::vector<std::string> record;
  std::string field;
  std::size_t i = 0;
  bool any = false;  // the current record has begun
  while (i < text.size()) {
    const char c = text[i];
    if (c == '"') {
      if (!field.empty()) return std::nullopt;
      ++i;
      for (;;) {
        if (i >= text.size()) return std::nullopt;  // unterminated
        if (text[i] == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            field.push_back('"');
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field.push_back(text[i++]);
      }
      if (i < text.size() && text[i] != ',' && text[i] != '\r' && text[i] != '\n') {
        return std::nullopt;
      }
      any = true;
      continue;
    }
    if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      any = true;
      ++i;
    } else if (c == '\r' || c == '\n') {
      if (c == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n')) return std::nullopt;
      i += c == '\r' ? 2 : 1;
      record.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(record));
      record.clear();
      any = false;
    } else {
      field.push_back(c);
      any = true;
      ++i;
    }
  }
  if (any) {  // a last record without its line break
    record.push_back(std::move(field));
    records.push_back(std::move(record));
  }
  return records;
}

}  // namespace pingpong::testing
