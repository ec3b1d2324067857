// kt_plot_csv (tools/plot_csv.hpp): the CSV is read row by row with its line numbers, every (colour, style) pair is
// one series with its colour and style, the values are scaled, bad input names the line and the column; the tool
// writes a PNG of the requested size and refuses what it cannot draw.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "kt_inverse/plot.hpp"
#include "plot_csv.hpp"
#include "run_process.hpp"

using namespace kt_inverse;
using kt_cosserat_sim::cli::runProcess;

namespace {

// Two mu values, each up and back down: the layout of kt_cosserat_sim/docs/tendon_friction_hysteresis.csv.
const std::string kLoops =
    "mu,branch,T1,x\n"
    "0,up,0,0.6\n"
    "0,up,5,0.2\n"
    "0,down,0,0.6\r\n"
    "\n"
    "0.2,up,0,0.6\n"
    "0.2,up,5,0.25\n"
    "0.2,down,2.5,0.3\n"
    "0.2,down,0,0.6\n";

cli::CsvTable table(const std::string& text) {
  std::istringstream in(text);
  return cli::readCsv(in, "loops.csv");
}

std::string errorOf(const std::string& text, const cli::CsvPlotOptions& o) {
  try {
    cli::csvChart(table(text), o, "loops.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PlotCsv, OneSeriesPerColourAndStyleValueScaled) {
  const cli::CsvTable t = table(kLoops);
  ASSERT_EQ(7u, t.rows.size());
  EXPECT_EQ(6, t.line[3]);         // the blank line 5 skipped, the numbering kept
  EXPECT_EQ("0.6", t.rows[2][3]);  // the '\r' of line 4 dropped

  cli::CsvPlotOptions o;
  o.x = "T1";
  o.y = "x";
  o.y_scale = 1000.0;
  o.colour_by = "mu";
  o.style_by = "branch";
  o.y_title = "tip x (mm)";
  const plot::Chart c = cli::csvChart(t, o, "loops.csv");
  ASSERT_EQ(4u, c.series.size());
  EXPECT_EQ("mu = 0, up", c.series[0].label);
  EXPECT_EQ("mu = 0.2, down", c.series[3].label);
  EXPECT_EQ(c.series[0].colour, c.series[1].colour);
  EXPECT_NE(c.series[0].colour, c.series[2].colour);
  EXPECT_EQ(plot::Series::kLine, c.series[2].style);
  EXPECT_EQ(plot::Series::kLineMarkers, c.series[3].style);
  EXPECT_EQ(2u, c.series[3].x.size());
  EXPECT_DOUBLE_EQ(2.5, c.series[3].x[0]);
  EXPECT_DOUBLE_EQ(300.0, c.series[3].y[0]);
  EXPECT_EQ("T1", c.x.title);
  EXPECT_EQ("tip x (mm)", c.y.title);

  o.colour_by.clear();
  o.style_by.clear();
  const plot::Chart one = cli::csvChart(t, o, "loops.csv");
  ASSERT_EQ(1u, one.series.size());
  EXPECT_EQ(7u, one.series[0].x.size());
  EXPECT_TRUE(one.series[0].label.empty());
}

TEST(PlotCsv, BadInputNamesTheLineAndTheColumn) {
  cli::CsvPlotOptions o;
  o.x = "T1";
  o.y = "x";
  EXPECT_EQ("loops.csv line 3: T1 ('five') is not a finite number",
            errorOf("mu,branch,T1,x\n0,up,0,0.6\n0,up,five,1\n", o));
  EXPECT_EQ("loops.csv line 2: x ('nan') is not a finite number", errorOf("mu,branch,T1,x\n0,up,0,nan\n", o));
  o.colour_by = "friction";
  EXPECT_EQ("loops.csv: --colour-by 'friction' is not a column; the columns are mu, branch, T1, x", errorOf(kLoops, o));
  EXPECT_THROW(table("a,b\n1,2\n3\n"), std::runtime_error);
  EXPECT_THROW(table(""), std::runtime_error);
  EXPECT_THROW(table("a,b\n\n"), std::runtime_error);
}

TEST(KtPlotCsvBinary, WritesThePngAndRefusesBadArguments) {
  const std::string dir = ::testing::TempDir() + "test_kt_plot_csv_" + std::to_string(::getpid());
  const std::string csv = dir + ".csv", png = dir + ".png";
  std::ofstream(csv) << kLoops;
  const std::string bin = std::string("'") + KT_PLOT_CSV_BINARY + "'";
  const std::string run = bin + " --csv '" + csv + "' --x T1 --y x --colour-by mu --style-by branch --width 640";
  const auto ok = runProcess(run + " --out '" + png + "'", "");
  ASSERT_EQ(0, ok.status) << ok.err;
  const plot::Image image = plot::readPng(png);
  EXPECT_EQ(640, image.width());
  EXPECT_EQ(600, image.height());
  const auto again = runProcess(run + " --out '" + png + "'", "");
  EXPECT_EQ(1, again.status);  // an existing output without --force
  EXPECT_EQ(0, runProcess(run + " --out '" + png + "' --force", "").status);
  const auto unknown = runProcess(bin + " --csv '" + csv + "' --x T1 --y tip --out '" + dir + "_2.png'", "");
  EXPECT_EQ(1, unknown.status);
  EXPECT_NE(std::string::npos, unknown.err.find("--y 'tip' is not a column")) << unknown.err;
  EXPECT_EQ(1, runProcess(bin + " --csv '" + csv + "' --x T1 --out '" + dir + "_2.png'", "").status);
  EXPECT_EQ(1, runProcess(run + " --width 50 --out '" + dir + "_2.png'", "").status);
  EXPECT_EQ(1, runProcess(run + " --out '" + csv + "' --force", "").status);  // the input as the output
  std::remove(csv.c_str());
  std::remove(png.c_str());
}
