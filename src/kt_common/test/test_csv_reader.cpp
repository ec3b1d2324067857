// csv_reader.hpp: the fields of each separator, comments and blank lines skipped, the header row recognised (and
// required where asked), the bounds on a line's length and the number of lines, errors naming the file and line.
#include "kt_common/csv_reader.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace {

using Rows = std::vector<std::vector<std::string>>;

// The rows of `text`, each prefixed by its line number.
Rows readAll(const std::string& text, const kt_common::CsvFormat& format = {}) {
  std::istringstream in(text);
  kt_common::CsvReader reader(in, "t.csv", format);
  Rows rows;
  while (reader.next()) {
    std::vector<std::string> row{std::to_string(reader.line())};
    row.insert(row.end(), reader.fields().begin(), reader.fields().end());
    rows.push_back(row);
  }
  return rows;
}

std::string errorOf(const std::string& text, const kt_common::CsvFormat& format = {}) {
  try {
    readAll(text, format);
  } catch (const kt_common::CsvError& e) {
    return e.what();
  }
  return "";
}

kt_common::CsvFormat blanksFormat() {
  kt_common::CsvFormat format;
  format.separator = kt_common::CsvSeparator::kCommaOrBlanks;
  return format;
}

}  // namespace

TEST(CsvReader, CommaFieldsAreTrimmedAndEmptyOnesKept) {
  EXPECT_EQ(readAll("a, b ,c\n\t x ,,\r\n"), (Rows{{"1", "a", "b", "c"}, {"2", "x", "", ""}}));
  EXPECT_EQ(readAll("a b,c"), (Rows{{"1", "a b", "c"}})) << "a blank inside a field, no newline at the end";
  EXPECT_EQ(readAll(","), (Rows{{"1", "", ""}}));
}

TEST(CsvReader, BlanksOrCommaSeparateFields) {
  EXPECT_EQ(readAll("1 2\t3\r\n4,5 , 6\n", blanksFormat()), (Rows{{"1", "1", "2", "3"}, {"2", "4", "5", "6"}}));
  EXPECT_EQ(readAll("1,,3\n", blanksFormat()), (Rows{{"1", "1", "", "3"}})) << "two commas: an empty field";
  EXPECT_EQ(readAll(",1\n1,\n", blanksFormat()), (Rows{{"1", "", "1"}, {"2", "1", ""}}));
}

TEST(CsvReader, CommentsAndBlankLinesAreSkippedAndKeepTheLineNumbers) {
  EXPECT_EQ(readAll("# head\n\n  \na,b # tail\n"), (Rows{{"4", "a", "b"}}));
  kt_common::CsvFormat whole_line;
  whole_line.comments = kt_common::CsvComments::kWholeLine;
  EXPECT_EQ(readAll("  # c\na#b,c\n", whole_line), (Rows{{"2", "a#b", "c"}})) << "'#' inside a line is data";
  kt_common::CsvFormat none;
  none.comments = kt_common::CsvComments::kNone;
  none.skip_blank_lines = false;
  EXPECT_EQ(readAll("#a\n\n", none), (Rows{{"1", "#a"}, {"2", ""}}));
}

TEST(CsvReader, TheFirstRowMayBeTheHeader) {
  kt_common::CsvFormat format;
  format.is_header = [](const std::vector<std::string>& fields) { return fields[0] == "name"; };
  EXPECT_EQ(readAll("# c\nname,v\na,1\nname,2\n", format), (Rows{{"3", "a", "1"}, {"4", "name", "2"}}))
      << "only the first row is a header";
  EXPECT_EQ(readAll("a,1\n", format), (Rows{{"1", "a", "1"}}));
  format.header_required = true;
  EXPECT_EQ(errorOf("a,1\n", format), "t.csv: no header line");
  EXPECT_EQ(errorOf("", format), "t.csv: no header line");
  EXPECT_EQ(readAll("name,v\n", format), Rows{});
}

TEST(CsvReader, BoundsALineAndTheNumberOfLines) {
  kt_common::CsvFormat format;
  format.max_line_length = 8;
  EXPECT_EQ(readAll("12345678\n", format), (Rows{{"1", "12345678"}}));
  EXPECT_EQ(errorOf("a\n123456789\n", format), "t.csv:2: a line longer than 8 characters");
  EXPECT_EQ(errorOf("a\n" + std::string(1000000, 'x'), format), "t.csv:2: a line longer than 8 characters")
      << "a line without a newline is not read whole";
  format.max_lines = 3;
  EXPECT_EQ(readAll("a\n#\n\n", format).size(), 1u);
  EXPECT_EQ(errorOf("a\n#\n\nb\n", format), "t.csv:4: more than 3 lines") << "comment and blank lines count";
  EXPECT_EQ(kt_common::CsvFormat{}.max_line_length, kt_common::kDefaultMaxCsvLineLength);
}

TEST(CsvReader, AReadErrorIsAnError) {
  std::istringstream in("a\n");
  in.setstate(std::ios::badbit);
  kt_common::CsvReader reader(in, "t.csv");
  try {
    reader.next();
    ADD_FAILURE() << "no error";
  } catch (const kt_common::CsvError& e) {
    EXPECT_STREQ(e.what(), "t.csv: read error");
  }
}

TEST(CsvReader, WhereNamesTheSourceAndLine) {
  std::istringstream in("\n\nx\n");
  kt_common::CsvReader reader(in, "dir/t.csv");
  ASSERT_TRUE(reader.next());
  EXPECT_EQ(reader.where(), "dir/t.csv:3");
  EXPECT_FALSE(reader.next());
  EXPECT_TRUE(reader.fields().empty());
}
