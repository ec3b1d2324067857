// The statistics of the paper's Table I ("Statistics of the training dataset"): min, max, mean and standard deviation
// of the tip's x, y and z coordinates, of its distance from the base (|p|) and of its distance from the rest tip
// (|p - p_rest|). Computed in metres; printed in millimetres, with the paper's rows and columns.
#pragma once

#include "kt_cosserat_sim/dataset.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

struct ColumnStatistics {
  double min = 0.0;
  double max = 0.0;
  double mean = 0.0;
  double std = 0.0;  // population standard deviation (divides by the count)
};

struct TableOne {
  static constexpr int kColumns = 5;  // x, y, z, distance from base, distance from rest
  std::array<ColumnStatistics, kColumns> columns{};
  std::size_t samples = 0;
};

// Statistics of the given tip positions (m); all zero for an empty set.
TableOne computeTableOne(const std::vector<Eigen::Vector3d>& tips, const Eigen::Vector3d& rest_tip);

enum class SplitSelection { kTrain, kTest, kAll };
const char* toString(SplitSelection selection);

// The converged steps of the episodes in `selection`.
std::vector<Eigen::Vector3d> selectTips(const Dataset& dataset, SplitSelection selection);

// A Markdown table in mm with one decimal, the paper's layout:
//   | Metric | x-coord. | y-coord. | z-coord. | dist. from base | dist. from rest |  rows Min. Max. Mean STD.
std::string formatTableOne(const TableOne& table);

}  // namespace cli
}  // namespace kt_cosserat_sim
