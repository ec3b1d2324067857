#include "calibration_samples.hpp"

#include "model_flags.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kt_cosserat_sim {
namespace calibration {
namespace {

// Fields are separated by a comma, blanks, or a comma with blanks around it; a comma with nothing before it (since
// the previous comma or the start of the line), or at the end of the line, leaves an empty field (an error later).
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool field_ended_by_blank = false;  // the last field ended at a blank: a comma next still belongs to it
  bool ends_with_comma = false;
  for (char c : line) {
    if (c == ',') {
      if (!field.empty() || !field_ended_by_blank) fields.push_back(field);
      field.clear();
      field_ended_by_blank = false;
      ends_with_comma = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      if (!field.empty()) {
        fields.push_back(field);
        field.clear();
        field_ended_by_blank = true;
        ends_with_comma = false;
      }
    } else {
      field.push_back(c);
      ends_with_comma = false;
    }
  }
  if (!field.empty() || ends_with_comma) fields.push_back(field);
  return fields;
}

// std::getline without a bound: a file without newlines would be read into memory whole. False at the end of input;
// throws SampleError for a line longer than kMaxCsvLineLength.
bool readLine(std::istream& in, std::string& line, const std::string& where) {
  line.clear();
  for (int c = in.get(); c != std::char_traits<char>::eof(); c = in.get()) {
    if (c == '\n') return true;
    if (line.size() == kMaxCsvLineLength) {
      throw SampleError(where + ": a line longer than " + std::to_string(kMaxCsvLineLength) + " characters");
    }
    line.push_back(static_cast<char>(c));
  }
  return !line.empty();
}

}  // namespace

std::vector<Sample> readSamplesCsv(std::istream& in, const std::string& source) {
  static const char* const kNames[] = {"T1", "T2", "T3", "T4", "x", "y", "z"};
  std::vector<Sample> samples;
  std::string line;
  int number = 0;
  bool first = true;
  while (readLine(in, line, source + ":" + std::to_string(number + 1))) {
    ++number;
    const std::string where = source + ":" + std::to_string(number);
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::vector<std::string> fields = splitFields(line);
    if (fields.empty()) continue;
    const bool header = first && std::none_of(fields.begin(), fields.end(), [](const std::string& f) {
                          return f.empty() || cli::parseDouble(f).has_value();
                        });
    first = false;
    if (header) continue;
    if (fields.size() != 7) {
      throw SampleError(where + ": " + std::to_string(fields.size()) + " fields, expected 7 (T1 T2 T3 T4 x y z)");
    }
    double values[7];
    for (int k = 0; k < 7; ++k) {
      const auto value = cli::parseFiniteDouble(fields[static_cast<std::size_t>(k)]);
      if (!value) {
        throw SampleError(where + ": " + kNames[k] + " '" + fields[static_cast<std::size_t>(k)] +
                          "' is not a finite number");
      }
      values[k] = *value;
    }
    Sample s;
    s.tensions << values[0], values[1], values[2], values[3];
    s.tip << values[4], values[5], values[6];
    s.where = where;
    if (samples.size() == kMaxSamples) {
      throw SampleError(where + ": more than " + std::to_string(kMaxSamples) + " samples");
    }
    samples.push_back(s);
  }
  if (in.bad()) throw SampleError(source + ": read error");
  if (samples.empty()) throw SampleError(source + ": no samples (lines of T1 T2 T3 T4 x y z)");
  return samples;
}

std::optional<std::string> validate(const PairingOptions& options) {
  if (!(std::isfinite(options.settle) && options.settle >= 0.0)) {
    return std::string("the settle time must be a non-negative number of seconds");
  }
  if (!(std::isfinite(options.tolerance) && options.tolerance >= 0.0)) {
    return std::string("the tension tolerance must be a non-negative number of newtons");
  }
  if (options.min_tips < 1) return std::string("at least one tip per hold is needed (min_tips >= 1)");
  return std::nullopt;
}

Pairing pairQuasiStatic(const std::vector<TimedTensions>& tensions, const std::vector<TimedTip>& tips,
                        const PairingOptions& options) {
  if (auto problem = validate(options)) throw std::invalid_argument(*problem);
  for (std::size_t i = 1; i < tensions.size(); ++i) {
    if (tensions[i].time < tensions[i - 1].time) throw std::invalid_argument("tensions are not in time order");
  }
  for (std::size_t i = 1; i < tips.size(); ++i) {
    if (tips[i].time < tips[i - 1].time) throw std::invalid_argument("tips are not in time order");
  }
  Pairing pairing;
  std::size_t tip = 0;
  for (std::size_t first = 0; first < tensions.size();) {
    std::size_t next = first + 1;
    Tensions sum = tensions[first].tensions;
    while (next < tensions.size() &&
           (tensions[next].tensions - tensions[first].tensions).cwiseAbs().maxCoeff() <= options.tolerance) {
      sum += tensions[next].tensions;
      ++next;
    }
    const double begin = tensions[first].time + options.settle;
    const bool last = next == tensions.size();
    const double end = last ? 0.0 : tensions[next].time;
    while (tip < tips.size() && tips[tip].time < begin) ++tip;
    Eigen::Vector3d tip_sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (; tip < tips.size() && (last || tips[tip].time < end); ++tip) {
      tip_sum += tips[tip].tip;
      ++count;
    }
    ++pairing.holds;
    std::ostringstream where;
    where << "hold " << pairing.holds << " at t = " << tensions[first].time << " s (" << next - first
          << " tension messages, " << count << " tips)";
    const Tensions mean = sum / static_cast<double>(next - first);
    if (count >= options.min_tips) {
      pairing.samples.push_back({mean, tip_sum / count, where.str()});
      pairing.sequence.push_back(pairing.samples.back());
    } else {
      ++pairing.holds_unsettled;
      pairing.sequence.push_back({mean, Eigen::Vector3d::Zero(), where.str(), false});
    }
    first = next;
  }
  return pairing;
}

}  // namespace calibration
}  // namespace kt_cosserat_sim
