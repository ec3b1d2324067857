#include "kt_common/csv_reader.hpp"

#include <utility>

namespace kt_common {
namespace {

constexpr const char* kBlanks = " \t\r";

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string trimmed(const std::string& s, std::size_t begin, std::size_t end) {
  while (begin < end && isBlank(s[begin])) ++begin;
  while (end > begin && isBlank(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

}  // namespace

CsvReader::CsvReader(std::istream& in, std::string source, CsvFormat format)
    : in_(in), source_(std::move(source)), format_(std::move(format)) {}

bool CsvReader::next() {
  while (readLine()) {
    if (format_.comments == CsvComments::kAnywhere) {
      const auto hash = raw_.find('#');
      if (hash != std::string::npos) raw_.resize(hash);
    }
    const auto first = raw_.find_first_not_of(kBlanks);
    if (format_.comments == CsvComments::kWholeLine && first != std::string::npos && raw_[first] == '#') continue;
    if (format_.skip_blank_lines && first == std::string::npos) continue;
    split(raw_);
    if (first_row_) {
      first_row_ = false;
      const bool header = format_.is_header && format_.is_header(fields_);
      if (format_.header_required && !header) throw CsvError(source_ + ": no header line");
      if (header) continue;
    }
    return true;
  }
  if (in_.bad()) throw CsvError(source_ + ": read error");
  if (format_.header_required && first_row_) throw CsvError(source_ + ": no header line");
  fields_.clear();
  return false;
}

// By characters, not std::getline: a file without newlines would otherwise be read into memory whole.
bool CsvReader::readLine() {
  raw_.clear();
  int c = in_.get();
  if (c == std::char_traits<char>::eof()) return false;
  if (static_cast<std::size_t>(line_) >= format_.max_lines) {
    throw CsvError(source_ + ":" + std::to_string(line_ + 1) + ": more than " + std::to_string(format_.max_lines) +
                   " lines");
  }
  ++line_;
  for (; c != std::char_traits<char>::eof(); c = in_.get()) {
    if (c == '\n') return true;
    if (raw_.size() == format_.max_line_length) {
      throw CsvError(where() + ": a line longer than " + std::to_string(format_.max_line_length) + " characters");
    }
    raw_.push_back(static_cast<char>(c));
  }
  return true;
}

void CsvReader::split(const std::string& text) {
  fields_.clear();
  if (format_.separator == CsvSeparator::kComma) {
    std::size_t begin = 0;
    for (std::size_t comma = text.find(','); comma != std::string::npos; comma = text.find(',', begin)) {
      fields_.push_back(trimmed(text, begin, comma));
      begin = comma + 1;
    }
    fields_.push_back(trimmed(text, begin, text.size()));
    return;
  }
  std::string field;
  bool field_ended_by_blank = false;  // the last field ended at a blank: a comma next still belongs to it
  bool ends_with_comma = false;
  for (char c : text) {
    if (c == ',') {
      if (!field.empty() || !field_ended_by_blank) fields_.push_back(field);
      field.clear();
      field_ended_by_blank = false;
      ends_with_comma = true;
    } else if (isBlank(c)) {
      if (!field.empty()) {
        fields_.push_back(field);
        field.clear();
        field_ended_by_blank = true;
        ends_with_comma = false;
      }
    } else {
      field.push_back(c);
      ends_with_comma = false;
    }
  }
  if (!field.empty() || ends_with_comma) fields_.push_back(field);
}

}  // namespace kt_common
