#include "plot_csv.hpp"

#include <algorithm>
#include <iterator>
#include <optional>
#include <stdexcept>

#include "model_flags.hpp"

namespace kt_inverse {
namespace cli {
namespace {

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
    fields.push_back(line.substr(start, comma - start));
  fields.push_back(line.substr(start));
  return fields;
}

std::size_t columnIndex(const CsvTable& table, const std::string& name, const char* flag, const std::string& source) {
  const auto it = std::find(table.columns.begin(), table.columns.end(), name);
  if (it != table.columns.end()) return static_cast<std::size_t>(it - table.columns.begin());
  std::string message = source + ": " + flag + " '" + name + "' is not a column; the columns are ";
  for (std::size_t i = 0; i < table.columns.size(); ++i) message += (i ? ", " : "") + table.columns[i];
  throw std::runtime_error(message);
}

// Matplotlib's tab10: ten colours told apart in print.
const plot::Rgb kPalette[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
                              {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
const plot::Series::Style kStyles[] = {plot::Series::kLine, plot::Series::kLineMarkers, plot::Series::kMarkers};

// The position of `value` among the distinct values seen so far, appended when new.
std::size_t ordinal(std::vector<std::string>& seen, const std::string& value) {
  const auto it = std::find(seen.begin(), seen.end(), value);
  if (it != seen.end()) return static_cast<std::size_t>(it - seen.begin());
  seen.push_back(value);
  return seen.size() - 1;
}

}  // namespace

CsvTable readCsv(std::istream& in, const std::string& source) {
  CsvTable table;
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = splitFields(line);
    if (table.columns.empty()) {
      table.columns = std::move(fields);
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw std::runtime_error(source + " line " + std::to_string(number) + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(table.columns.size()));
    }
    table.rows.push_back(std::move(fields));
    table.line.push_back(number);
  }
  if (in.bad()) throw std::runtime_error(source + ": read error");
  if (table.columns.empty()) throw std::runtime_error(source + ": empty (no header line)");
  if (table.rows.empty()) throw std::runtime_error(source + ": no rows after the header");
  return table;
}

plot::Chart csvChart(const CsvTable& table, const CsvPlotOptions& o, const std::string& source) {
  const std::size_t x = columnIndex(table, o.x, "--x", source), y = columnIndex(table, o.y, "--y", source);
  const bool by_colour = !o.colour_by.empty(), by_style = !o.style_by.empty();
  const std::size_t colour = by_colour ? columnIndex(table, o.colour_by, "--colour-by", source) : 0;
  const std::size_t style = by_style ? columnIndex(table, o.style_by, "--style-by", source) : 0;

  plot::Chart chart;
  chart.title = o.title;
  chart.x.title = o.x_title.empty() ? o.x : o.x_title;
  chart.y.title = o.y_title.empty() ? o.y : o.y_title;
  chart.width = o.width;
  chart.height = o.height;
  std::vector<std::string> keys, colours, styles;  // series keys, distinct colour values, distinct style values
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<std::string>& row = table.rows[r];
    double value[2];
    for (int axis = 0; axis < 2; ++axis) {
      const std::size_t c = axis == 0 ? x : y;
      const std::optional<double> v = kt_cosserat_sim::cli::parseFiniteDouble(row[c]);
      if (!v) {
        throw std::runtime_error(source + " line " + std::to_string(table.line[r]) + ": " + table.columns[c] + " ('" +
                                 row[c] + "') is not a finite number");
      }
      value[axis] = *v * (axis == 0 ? o.x_scale : o.y_scale);
    }
    const std::string colour_value = by_colour ? row[colour] : "", style_value = by_style ? row[style] : "";
    const std::size_t k = ordinal(keys, colour_value + '\n' + style_value);
    if (k == chart.series.size()) {
      plot::Series s;
      s.colour = kPalette[ordinal(colours, colour_value) % std::size(kPalette)];
      s.style = kStyles[ordinal(styles, style_value) % std::size(kStyles)];
      if (by_colour) s.label = o.colour_by + " = " + colour_value;
      if (by_style) s.label += (by_colour ? ", " : "") + style_value;
      chart.series.push_back(s);
    }
    chart.series[k].x.push_back(value[0]);
    chart.series[k].y.push_back(value[1]);
  }
  return chart;
}

}  // namespace cli
}  // namespace kt_inverse
