#include "kt_cosserat_sim/calibration_samples.hpp"

#include "kt_common/csv_reader.hpp"
#include "kt_common/numbers.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kt_cosserat_sim {
namespace calibration {
std::vector<Sample> readSamplesCsv(std::istream& in, const std::string& source) {
  static const char* const kNames[] = {"T1", "T2", "T3", "T4", "x", "y", "z"};
  kt_common::CsvFormat format;
  format.separator = kt_common::CsvSeparator::kCommaOrBlanks;
  format.is_header = [](const std::vector<std::string>& fields) {
    return std::none_of(fields.begin(), fields.end(),
                        [](const std::string& f) { return f.empty() || kt_common::parseDouble(f).has_value(); });
  };
  kt_common::CsvReader reader(in, source, format);
  std::vector<Sample> samples;
  try {
    while (reader.next()) {
      const std::vector<std::string>& fields = reader.fields();
      const std::string where = reader.where();
      if (fields.size() != 7) {
        throw SampleError(where + ": " + std::to_string(fields.size()) + " fields, expected 7 (T1 T2 T3 T4 x y z)");
      }
      double values[7];
      for (int k = 0; k < 7; ++k) {
        const auto value = kt_common::parseFiniteDouble(fields[static_cast<std::size_t>(k)]);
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
  } catch (const kt_common::CsvError& e) {
    throw SampleError(e.what());
  }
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
