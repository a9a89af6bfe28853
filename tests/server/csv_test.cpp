// The RFC 4180 writer of the exports (server/api/csv.hpp), read back by the tests' own reader.
#include "server/api/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/server/csv_reader.hpp"

namespace pingpong::testing {
namespace {

using api::csv_field;
using api::CsvWriter;

TEST(CsvTest, QuotesOnlyWhatMustBeQuoted) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\rhere"), "\"cr\rhere\"");
  EXPECT_EQ(csv_field(" padded "), "\" padded \"");
  EXPECT_EQ(csv_field("\""), "\"\"\"\"");
}

TEST(CsvTest, WritesRecordsWithCrlfAndTypedFields) {
  CsvWriter w;
  w.text("a").integer(std::int64_t{-3}).unsigned_integer(std::uint64_t{18446744073709551615u});
  w.end_row();
  w.number(0.1).flag(true).flag(std::optional<bool>()).number(std::optional<double>());
  w.number(std::numeric_limits<double>::quiet_NaN()).text(std::optional<std::string>("x"));
  w.end_row();
  EXPECT_EQ(w.str(), "a,-3,18446744073709551615\r\n0.1,true,,,,x\r\n");
  // The shortest round-trip form reads back to the same double.
  CsvWriter n;
  n.number(1.0 / 3.0);
  EXPECT_EQ(std::stod(n.str()), 1.0 / 3.0);
}

TEST(CsvTest, TrickyFieldsReadBackAsWritten) {
  const std::vector<std::string> fields = {
      "",      "plain",  "a,b", "\"quoted\"", "multi\r\nline\nfield", "[{\"q\":\"x\",\"w\":0.5}]",
      " lead", "trail ", ",",   "\"\""};
  CsvWriter w;
  for (const auto& f : fields) w.text(f);
  w.end_row();
  for (const auto& f : fields) w.text(f + "!");
  w.end_row();
  const auto records = read_csv(w.str());
  ASSERT_TRUE(records) << w.str();
  ASSERT_EQ(records->size(), 2u);
  EXPECT_EQ((*records)[0], fields);
  for (std::size_t i = 0; i < fields.size(); ++i) EXPECT_EQ((*records)[1][i], fields[i] + "!");
}

TEST(CsvTest, TheTestReaderRefusesWhatIsNotCsv) {
  EXPECT_FALSE(read_csv("a\"b,c\r\n"));
  EXPECT_FALSE(read_csv("\"open,c\r\n"));
  EXPECT_FALSE(read_csv("\"closed\"x,c\r\n"));
  const auto ok = read_csv("a,b\r\n,\r\n");
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, (CsvRecords{{"a", "b"}, {"", ""}}));
}

}  // namespace
}  // namespace pingpong::testing
