// kt_plot_csv: a PNG line chart of two columns of a CSV file (tools/plot_csv.hpp), with the plotting of the loss
// plots (plot.hpp). Example, the tendon-friction hysteresis figure (kt_cosserat_sim/docs/limb_model.md):
//
//   kt_plot_csv --csv tendon_friction_hysteresis.csv --x T1 --y x --y-scale 1000 --colour-by mu --style-by branch
//               --x-title "T1 (N)" --y-title "tip x (mm)" --out hysteresis.png
//
// Exit status 0 written, 1 usage error, unreadable or bad CSV, or an output that cannot be written.
#include <exception>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "model_flags.hpp"
#include "output_file.hpp"
#include "plot_csv.hpp"

namespace {

namespace sim = kt_cosserat_sim::cli;
using kt_inverse::cli::CsvPlotOptions;

const char* const kUsage =
    "usage: kt_plot_csv --csv FILE --x COLUMN --y COLUMN --out FILE.png [options]\n"
    "\n"
    "Draws a line chart of two columns of a CSV file (a header line of names, then comma-separated rows), one\n"
    "series per distinct value pair of --colour-by and --style-by.\n"
    "\n"
    "options:\n"
    "  --csv FILE             the CSV file\n"
    "  --x COLUMN, --y COLUMN the columns on the axes (finite numbers on every row)\n"
    "  --x-scale F, --y-scale F  multiply the values (e.g. 1000: m to mm; default 1)\n"
    "  --colour-by COLUMN     one colour per value of this column\n"
    "  --style-by COLUMN      one line style per value: the first a line, the second a line with markers, the\n"
    "                         third markers only\n"
    "  --x-title T, --y-title T  axis titles (default: the column names); --title T the chart's\n"
    "  --width PX, --height PX   the image (default 900 x 600, each in [200, 4000])\n"
    "  --out FILE.png         the PNG (an existing file is refused without --force)\n";

int usageError(const std::string& message) {
  std::cerr << "kt_plot_csv: " << message << "\nTry 'kt_plot_csv --help'.\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CsvPlotOptions o;
  std::string csv, out;
  bool force = false;
  std::map<std::string, std::string*> text = {{"--csv", &csv},
                                              {"--out", &out},
                                              {"--x", &o.x},
                                              {"--y", &o.y},
                                              {"--colour-by", &o.colour_by},
                                              {"--style-by", &o.style_by},
                                              {"--title", &o.title},
                                              {"--x-title", &o.x_title},
                                              {"--y-title", &o.y_title}};
  std::map<std::string, double*> scales = {{"--x-scale", &o.x_scale}, {"--y-scale", &o.y_scale}};
  std::map<std::string, int*> sizes = {{"--width", &o.width}, {"--height", &o.height}};
  sim::ArgCursor cursor(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
  while (!cursor.done()) {
    const std::string flag = cursor.next();
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage << sim::forceFlagHelp();
      return 0;
    }
    if (flag == "--force") {
      if (cursor.hasInlineValue()) return usageError("--force takes no value");
      force = true;
      continue;
    }
    if (!text.count(flag) && !scales.count(flag) && !sizes.count(flag)) {
      return usageError(flag.rfind("-", 0) == 0 ? "unknown option '" + flag + "'"
                                                : "unexpected argument '" + flag + "'");
    }
    const std::optional<std::string> value = cursor.value();
    if (!value || value->empty()) return usageError(flag + " needs a value");
    if (text.count(flag)) {
      *text[flag] = *value;
    } else if (scales.count(flag)) {
      const std::optional<double> v = sim::parseFiniteDouble(*value);
      if (!v || *v == 0.0) return usageError(flag + ": '" + *value + "' is not a finite non-zero number");
      *scales[flag] = *v;
    } else {
      const std::optional<int> v = sim::parseInt(*value);
      if (!v || *v < 200 || *v > 4000) return usageError(flag + ": '" + *value + "' is not an integer in [200, 4000]");
      *sizes[flag] = *v;
    }
  }
  for (const auto& [flag, field] :
       {std::pair<const char*, const std::string*>{"--csv", &csv}, {"--x", &o.x}, {"--y", &o.y}, {"--out", &out}}) {
    if (field->empty()) return usageError(std::string(flag) + " is required");
  }
  try {
    const sim::OutputTarget target{out, force, {csv}, false};
    if (auto problem = sim::outputProblem(target)) throw std::runtime_error(*problem);
    std::ifstream in(csv);
    if (!in) throw std::runtime_error("cannot read " + csv);
    const kt_inverse::plot::Chart chart = kt_inverse::cli::csvChart(kt_inverse::cli::readCsv(in, csv), o, csv);
    sim::writeOutputBytes(target, kt_inverse::plot::encodePng(kt_inverse::plot::renderChart(chart)));
  } catch (const std::exception& e) {
    std::cerr << "kt_plot_csv: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
