// kt_plot_csv: a line chart (plot.hpp's renderChart, the engine of the loss plots) from a CSV file that a tool wrote,
// e.g. the tendon-friction hysteresis of kt_cosserat_sim/docs/tendon_friction_hysteresis.csv (tip x against T1 up
// and back down, one curve per mu). The pieces of the tool, testable without a process.
//
//   input   a CSV file: a header line of column names, then rows of as many comma-separated fields (no quoting;
//           blank lines skipped). The --x and --y columns must hold finite numbers on every row.
//   series  one per distinct (--colour-by value, --style-by value) pair, in the order the rows first show them:
//           the colour by the --colour-by value (a palette of ten), the style by the --style-by value (its first
//           value a line, the second a line with markers, the third markers only, then again); the legend says
//           "COLUMN = VALUE, VALUE". Without either flag every row is one series.
//   errors  std::runtime_error "FILE: ..." / "FILE line N: ..." naming the column or the field at fault.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "kt_inverse/plot.hpp"

namespace kt_inverse {
namespace cli {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  ///< each of columns.size() fields
  std::vector<int> line;                       ///< the physical line of each row (1 = the header)
};

/// Reads a CSV as the header above describes (a trailing '\r' of a line ignored); `source` names it in errors.
CsvTable readCsv(std::istream& in, const std::string& source);

struct CsvPlotOptions {
  std::string x, y;                     ///< column names (required)
  std::string colour_by, style_by;      ///< column names; empty: none
  double x_scale = 1.0, y_scale = 1.0;  ///< the values are multiplied by these (e.g. 1000: m to mm)
  std::string title, x_title, y_title;  ///< empty axis titles: the column names
  int width = 900, height = 600;
};

/// The chart of `table`; throws std::runtime_error naming `source` for an unknown column or a field that is not a
/// finite number.
plot::Chart csvChart(const CsvTable& table, const CsvPlotOptions& options, const std::string& source);

}  // namespace cli
}  // namespace kt_inverse
