#include "tendon_sequence.hpp"

#include "kt_common/csv_reader.hpp"
#include "kt_common/numbers.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

namespace kt_bringup {
namespace {

namespace fs = std::filesystem;

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A number of a record: any that parseDouble takes (the tip of a solve that did not converge may be nan).
bool parseRecordNumber(const std::string& text, double& value) {
  const std::optional<double> parsed = kt_common::parseDouble(text);
  if (parsed) value = *parsed;
  return parsed.has_value();
}

// A record line can be longer than a sequence line by its numbers, around a label of up to a sequence line's length.
constexpr std::size_t kMaxRecordLineLength = 2 * kt_common::kDefaultMaxCsvLineLength;

// Values that print as zero print as "0", not "-0".
double withoutNegativeZero(double value, double resolution) { return std::abs(value) < resolution ? 0.0 : value; }

}  // namespace

std::vector<TendonStep> parseTendonSequence(std::istream& in, const std::string& source, double max_tension) {
  kt_common::CsvFormat format;
  format.comments = kt_common::CsvComments::kWholeLine;
  format.is_header = [](const std::vector<std::string>& fields) {
    return fields.size() == 5 && lower(fields[0]) == "label" && lower(fields[1]) == "t1";
  };
  kt_common::CsvReader reader(in, source, format);
  std::vector<TendonStep> steps;
  try {
    while (reader.next()) {
      const std::vector<std::string>& fields = reader.fields();
      auto fail = [&](const std::string& problem) { throw SequenceError(reader.where() + ": " + problem); };
      if (fields.size() != 5) {
        fail("expected 5 comma-separated fields (label,T1,T2,T3,T4), got " + std::to_string(fields.size()));
      }
      TendonStep step;
      step.label = fields[0];
      step.line = reader.line();
      if (step.label.empty()) fail("empty label");
      for (int i = 0; i < kTendonCount; ++i) {
        const std::string& text = fields[1 + i];
        const std::optional<double> T = kt_common::parseDouble(text);
        std::ostringstream problem;
        if (!T) {
          problem << "T" << i + 1 << " = '" << text << "' is not a number";
        } else if (!std::isfinite(*T)) {
          problem << "T" << i + 1 << " = " << text << " is not finite";
        } else if (*T < 0.0) {
          problem << "T" << i + 1 << " = " << *T << " N is negative; tendons can only pull";
        } else if (*T > max_tension) {
          problem << "T" << i + 1 << " = " << *T << " N is above the maximum of " << max_tension << " N";
        }
        if (!problem.str().empty()) fail(problem.str());
        step.tension[i] = *T;
      }
      steps.push_back(step);
    }
  } catch (const kt_common::CsvError& e) {
    throw SequenceError(e.what());
  }
  if (steps.empty()) throw SequenceError(source + ": no steps (expected lines 'label,T1,T2,T3,T4')");
  return steps;
}

std::vector<TendonStep> loadTendonSequence(const std::string& path, double max_tension) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw SequenceError(path + ": is a directory, not a sequence file");
  std::ifstream in(path);
  if (!in) throw SequenceError(path + ": cannot open the sequence file");
  return parseTendonSequence(in, path, max_tension);
}

void writeTipCsv(std::ostream& out, const std::vector<TipRecord>& records) {
  out << "step,T1_N,T2_N,T3_N,T4_N,x_m,y_m,z_m,converged,label\n";
  char buffer[64];
  for (const TipRecord& r : records) {
    out << r.step;
    out << std::setprecision(10);
    for (double T : r.command.tension) out << ',' << T;
    // Nanometres: finer than the solver's tolerance, and readable.
    for (double x : r.tip) {
      std::snprintf(buffer, sizeof buffer, ",%.9f", withoutNegativeZero(x, 5e-10));
      out << buffer;
    }
    out << ',' << (r.converged ? 1 : 0) << ',' << r.command.label << '\n';
  }
}

kt_common::OutputTarget tipCsvTarget(const std::string& path, const std::string& sequence_file) {
  return {path, /*force=*/true, {sequence_file}, /*create_folders=*/true};
}

void writeTipCsvFile(const kt_common::OutputTarget& target, const std::vector<TipRecord>& records) {
  kt_common::writeOutputStream(target, [&](std::ostream& out) { writeTipCsv(out, records); });
}

std::vector<TipRecord> readTipCsvFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  kt_common::CsvFormat format;
  format.comments = kt_common::CsvComments::kNone;
  format.skip_blank_lines = false;
  format.is_header = [](const std::vector<std::string>& fields) { return fields.size() > 1 && fields[0] == "step"; };
  format.header_required = true;
  format.max_line_length = kMaxRecordLineLength;
  kt_common::CsvReader reader(in, path, format);
  std::vector<TipRecord> records;
  while (reader.next()) {
    const std::vector<std::string>& f = reader.fields();
    TipRecord r;
    std::optional<int> step = f.size() == 10 ? kt_common::parseInt(f[0]) : std::nullopt;
    bool ok = step.has_value();
    r.step = ok ? *step : 0;
    for (int i = 0; ok && i < kTendonCount; ++i) ok = parseRecordNumber(f[1 + i], r.command.tension[i]);
    for (int i = 0; ok && i < 3; ++i) ok = parseRecordNumber(f[5 + i], r.tip[i]);
    ok = ok && (f[8] == "0" || f[8] == "1");
    if (!ok) throw std::runtime_error(reader.where() + ": malformed record line");
    r.converged = f[8] == "1";
    r.command.label = f[9];
    records.push_back(r);
  }
  return records;
}

std::string tableHeader() {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%4s  %-18s %6s %6s %6s %6s  %10s %10s %10s  %s", "step", "label", "T1/N",
                "T2/N", "T3/N", "T4/N", "x/mm", "y/mm", "z/mm", "converged");
  return buffer;
}

std::string tableRow(const TipRecord& r) {
  char buffer[200];
  const auto& T = r.command.tension;
  std::snprintf(buffer, sizeof buffer, "%4d  %-18.18s %6.2f %6.2f %6.2f %6.2f  %10.3f %10.3f %10.3f  %s", r.step,
                r.command.label.c_str(), T[0], T[1], T[2], T[3], withoutNegativeZero(1e3 * r.tip[0], 5e-4),
                withoutNegativeZero(1e3 * r.tip[1], 5e-4), withoutNegativeZero(1e3 * r.tip[2], 5e-4),
                r.converged ? "yes" : "NO");
  return buffer;
}

std::string resolvePath(const std::string& path) {
  if (trim(path).empty()) throw std::runtime_error("empty path");
  std::string expanded = path;
  if (expanded == "~" || expanded.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    if (!home || !*home) throw std::runtime_error("cannot expand '~' in " + path + ": HOME is not set");
    expanded = std::string(home) + expanded.substr(1);
  }
  const fs::path absolute = fs::absolute(expanded);
  const fs::path name = absolute.filename();
  const bool plain_name = !name.empty() && name != "." && name != "..";
  std::error_code ec;
  fs::path resolved =
      plain_name ? fs::weakly_canonical(absolute.parent_path(), ec) / name : fs::weakly_canonical(absolute, ec);
  if (ec) resolved = absolute.lexically_normal();
  return resolved.string();
}

}  // namespace kt_bringup
