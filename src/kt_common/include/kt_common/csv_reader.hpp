// The one reader of the line-based tables the tools read (calibration samples, tendon sequences, waypoints, tip
// records): it splits lines into fields, skips comments and blank lines, recognises a header row, and bounds what a
// crafted file can make it hold. What the fields mean is the caller's: it parses them (numbers.hpp) and names the
// file and line of a bad one with where().
#pragma once

#include <cstddef>
#include <functional>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_common {

// A file the reader cannot read: "<source>:<line>: <problem>" (a line too long, too many lines), "<source>: no header
// line", "<source>: read error".
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class CsvSeparator {
  // Fields between commas, blanks (space, tab, CR) around each trimmed: n commas give n + 1 fields, empty ones
  // included ("a,,b", a trailing comma).
  kComma,
  // Fields separated by blanks, a comma, or a comma with blanks around it ("1 2", "1,2", "1 , 2"); a comma with
  // nothing before it (since the previous comma or the start of the line), or at the end of the line, leaves an empty
  // field.
  kCommaOrBlanks,
};

enum class CsvComments {
  kNone,
  kWholeLine,  // a line whose first non-blank character is '#'
  kAnywhere,   // '#' up to the end of the line
};

constexpr std::size_t kDefaultMaxCsvLineLength = 4096;   // characters, without the newline
constexpr std::size_t kDefaultMaxCsvLines = 10'000'000;  // lines of any kind, comments and blank ones included

struct CsvFormat {
  CsvSeparator separator = CsvSeparator::kComma;
  CsvComments comments = CsvComments::kAnywhere;
  bool skip_blank_lines = true;  // false: a blank line is a row of one empty field
  // Asked about the first row (the first line left after comments and blank lines): true when it is the header,
  // which next() then passes over. Unset: no header.
  std::function<bool(const std::vector<std::string>& fields)> is_header;
  bool header_required = false;  // a first row that is not the header (or no row at all) is a CsvError
  // Bounds, so that no file makes the reader hold or scan without end: a longer line or one more line is a CsvError.
  std::size_t max_line_length = kDefaultMaxCsvLineLength;
  std::size_t max_lines = kDefaultMaxCsvLines;
};

// Reads rows one at a time; holds one line.
//   kt_common::CsvReader reader(in, path, format);
//   while (reader.next()) use(reader.fields(), reader.where());
class CsvReader {
 public:
  CsvReader(std::istream& in, std::string source, CsvFormat format = {});

  // Moves to the next row; false at the end of the input. Throws CsvError.
  bool next();
  const std::vector<std::string>& fields() const { return fields_; }
  // The row's line, 1-based, and "<source>:<line>" for messages.
  int line() const { return line_; }
  std::string where() const { return source_ + ":" + std::to_string(line_); }
  const std::string& source() const { return source_; }

 private:
  bool readLine();  // the next line into raw_; false at the end of the input
  void split(const std::string& text);

  std::istream& in_;
  std::string source_;
  CsvFormat format_;
  std::string raw_;
  std::vector<std::string> fields_;
  int line_ = 0;
  bool first_row_ = true;
};

}  // namespace kt_common
