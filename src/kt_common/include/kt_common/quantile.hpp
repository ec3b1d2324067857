// The one quantile of the stack's reports and benchmarks (their medians, p95 and p99), so that a figure means the same
// in every table: the nearest-rank definition, the smallest value with at least q of the values at or below it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace kt_common {

// The q-quantile (q in [0, 1]) of `values` by nearest rank: the value of rank ceil(q n) of the n values sorted, the
// smallest for q = 0. p99 of 100 values is the second largest; of 1000, the eleventh largest. NaN for no values.
inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  // Less a rounding error's worth: 0.07 * 100 is 7.000000000000001 in doubles, and its rank is 7, not 8.
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size()) - 1e-9);
  const std::size_t k = rank < 1.0 ? 0 : std::min(values.size(), static_cast<std::size_t>(rank)) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace kt_common
