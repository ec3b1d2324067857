#include "table_one.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace kt_cosserat_sim {
namespace cli {

TableOne computeTableOne(const std::vector<Eigen::Vector3d>& tips, const Eigen::Vector3d& rest_tip) {
  TableOne table;
  table.samples = tips.size();
  if (tips.empty()) return table;
  auto value = [&](const Eigen::Vector3d& p, int column) {
    if (column < 3) return p(column);
    return column == 3 ? p.norm() : (p - rest_tip).norm();
  };
  const double n = static_cast<double>(tips.size());
  for (int c = 0; c < TableOne::kColumns; ++c) {
    ColumnStatistics& stats = table.columns[static_cast<std::size_t>(c)];
    stats.min = std::numeric_limits<double>::infinity();
    stats.max = -std::numeric_limits<double>::infinity();
    double sum = 0.0;
    for (const Eigen::Vector3d& p : tips) {
      const double v = value(p, c);
      stats.min = std::min(stats.min, v);
      stats.max = std::max(stats.max, v);
      sum += v;
    }
    stats.mean = sum / n;
    double squares = 0.0;  // second pass: no cancellation
    for (const Eigen::Vector3d& p : tips) squares += (value(p, c) - stats.mean) * (value(p, c) - stats.mean);
    stats.std = std::sqrt(squares / n);
  }
  return table;
}

const char* toString(SplitSelection selection) {
  switch (selection) {
    case SplitSelection::kTrain: return "train";
    case SplitSelection::kTest: return "test";
    case SplitSelection::kAll: return "all";
  }
  return "unknown";
}

std::vector<Eigen::Vector3d> selectTips(const Dataset& dataset, SplitSelection selection) {
  std::vector<Eigen::Vector3d> tips;
  for (int e = 0; e < dataset.episodes; ++e) {
    const int split = dataset.split[static_cast<std::size_t>(e)];
    if ((selection == SplitSelection::kTrain && split != 0) || (selection == SplitSelection::kTest && split != 1)) {
      continue;
    }
    for (int s = 0; s < dataset.steps; ++s) {
      if (dataset.converged[dataset.stepIndex(e, s)]) tips.push_back(dataset.tip(e, s));
    }
  }
  return tips;
}

std::string formatTableOne(const TableOne& table) {
  static const char* const kHeader[] = {"x-coord.", "y-coord.", "z-coord.", "dist. from base", "dist. from rest"};
  static const char* const kRows[] = {"Min.", "Max.", "Mean", "STD"};
  auto cell = [](double metres) {
    double mm = 1e3 * metres;
    if (std::abs(mm) < 0.05) mm = 0.0;  // no "-0.0"
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.1f", mm);
    return std::string(buffer);
  };
  auto pad = [](const std::string& text, std::size_t width) {
    return text.size() >= width ? text : std::string(width - text.size(), ' ') + text;
  };
  std::string out = "| Metric";
  for (const char* h : kHeader) out += std::string(" | ") + h;
  out += " |\n|:-------|";
  for (const char* h : kHeader) out += std::string(std::char_traits<char>::length(h) + 1, '-') + ":|";
  out += "\n";
  for (int r = 0; r < 4; ++r) {
    std::string line = "| ";
    line += kRows[r];
    line += std::string(6 - std::char_traits<char>::length(kRows[r]), ' ');
    for (int c = 0; c < TableOne::kColumns; ++c) {
      const ColumnStatistics& stats = table.columns[static_cast<std::size_t>(c)];
      const double v = r == 0 ? stats.min : r == 1 ? stats.max : r == 2 ? stats.mean : stats.std;
      line += " | " + pad(cell(v), std::char_traits<char>::length(kHeader[c]));
    }
    out += line + " |\n";
  }
  return out;
}

}  // namespace cli
}  // namespace kt_cosserat_sim
