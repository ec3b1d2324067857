// The demo's sequence file and tip record, without ROS.
#include "tendon_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

using namespace kt_bringup;

namespace {

std::string errorOf(const std::string& text, double max_tension = 10.0) {
  std::istringstream in(text);
  try {
    parseTendonSequence(in, "seq.csv", max_tension);
  } catch (const SequenceError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TendonSequence, ParsesStepsCommentsAndHeader) {
  std::istringstream in(
      "# comment\n\nlabel,T1,T2,T3,T4\nrelax,0,0,0,0\n  pull one , 2.5 , 0,0 ,1e-1\r\n# end\nall,10,10,10,10\n");
  const auto steps = parseTendonSequence(in, "seq.csv", 10.0);
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].label, "relax");
  EXPECT_EQ(steps[1].label, "pull one");
  EXPECT_EQ(steps[1].tension[0], 2.5);
  EXPECT_EQ(steps[1].tension[3], 0.1);
  EXPECT_EQ(steps[1].line, 5);
  EXPECT_EQ(steps[2].tension[2], 10.0);
}

TEST(TendonSequence, BadInputNamesFileLineAndProblem) {
  EXPECT_EQ(errorOf("a,1,2,3\n"), "seq.csv:1: expected 5 comma-separated fields (label,T1,T2,T3,T4), got 4");
  EXPECT_EQ(errorOf("a,1,2,3,4,5\n"), "seq.csv:1: expected 5 comma-separated fields (label,T1,T2,T3,T4), got 6");
  EXPECT_EQ(errorOf("ok,0,0,0,0\nb,1,x,0,0\n"), "seq.csv:2: T2 = 'x' is not a number");
  EXPECT_EQ(errorOf("b,1,2abc,0,0\n"), "seq.csv:1: T2 = '2abc' is not a number");
  EXPECT_EQ(errorOf("b,1,,0,0\n"), "seq.csv:1: T2 = '' is not a number");
  EXPECT_EQ(errorOf("b,nan,0,0,0\n"), "seq.csv:1: T1 = nan is not finite");
  EXPECT_EQ(errorOf("b,0,0,-1,0\n"), "seq.csv:1: T3 = -1 N is negative; tendons can only pull");
  EXPECT_EQ(errorOf("b,0,0,0,12\n"), "seq.csv:1: T4 = 12 N is above the maximum of 10 N");
  EXPECT_EQ(errorOf(",0,0,0,0\n"), "seq.csv:1: empty label");
  EXPECT_EQ(errorOf("# nothing\n\n"), "seq.csv: no steps (expected lines 'label,T1,T2,T3,T4')");
  EXPECT_EQ(errorOf("a,1,2,3,4,\n"), "seq.csv:1: expected 5 comma-separated fields (label,T1,T2,T3,T4), got 6");
}

TEST(TendonSequence, MissingFileIsAClearError) {
  try {
    loadTendonSequence("/nonexistent/seq.csv", 10.0);
    FAIL();
  } catch (const SequenceError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/seq.csv: cannot open the sequence file");
  }
  EXPECT_THROW(loadTendonSequence("/tmp", 10.0), SequenceError);
}

TEST(TendonSequence, TheDemoSequenceIsValid) {
  const auto steps = loadTendonSequence(KT_DEMO_SEQUENCE, 10.0);
  EXPECT_GE(steps.size(), 8u);
  EXPECT_EQ(steps.front().label, "relax");
}

TEST(TipRecord, CsvRoundTripToTheNanometre) {
  std::vector<TipRecord> records(2);
  records[0].step = 1;
  records[0].command.label = "relax";
  records[0].tip = {0.6, 0.0, -0.0};
  records[0].converged = true;
  records[1].step = 2;
  records[1].command.label = "pull";
  records[1].command.tension = {5.0, 0.0, 0.25, 0.0};
  records[1].tip = {0.41234567890123456, 0.31415926535897931, -1.0e-12};
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "kt_bringup_test_record";
  std::filesystem::remove_all(dir);
  const std::string path = (dir / "sub" / "tips.csv").string();
  writeTipCsvFile(tipCsvTarget(path, KT_DEMO_SEQUENCE), records);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "sub"), {}), 1);  // no temporary left
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "step,T1_N,T2_N,T3_N,T4_N,x_m,y_m,z_m,converged,label");
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "1,0,0,0,0,0.600000000,0.000000000,0.000000000,1,relax");
  const auto back = readTipCsvFile(path);
  ASSERT_EQ(back.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(back[k].step, records[k].step);
    EXPECT_EQ(back[k].command.label, records[k].command.label);
    EXPECT_EQ(back[k].command.tension, records[k].command.tension);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[k].tip[i], records[k].tip[i], 5e-10);
    EXPECT_EQ(back[k].converged, records[k].converged);
  }
  std::filesystem::remove_all(dir);
}

// The record never goes through a symbolic link (at the record, or at the fixed PATH.tmp of earlier versions) nor
// onto the sequence file; a later record is still written.
TEST(TipRecord, NeverWritesThroughALinkOrOverTheSequence) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "kt_bringup_test_record_links";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string victim = (dir / "victim.txt").string(), sequence = (dir / "seq.csv").string();
  std::ofstream(victim) << "precious";
  std::ofstream(sequence) << "relax,0,0,0,0\n";
  const std::vector<TipRecord> records(1);
  const auto text = [](const std::string& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  fs::create_symlink(victim, dir / "tips.csv.tmp");
  writeTipCsvFile(tipCsvTarget((dir / "tips.csv").string(), sequence), records);
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir / "tips.csv")));
  fs::create_symlink(victim, dir / "link.csv");
  EXPECT_THROW(writeTipCsvFile(tipCsvTarget((dir / "link.csv").string(), sequence), records), std::runtime_error);
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  // resolvePath keeps a link that is the last component: the writer sees it.
  EXPECT_EQ(resolvePath((dir / "link.csv").string()), fs::canonical(dir).string() + "/link.csv");
  const std::optional<std::string> same = kt_common::outputProblem(tipCsvTarget(sequence, sequence));
  ASSERT_TRUE(same.has_value());
  EXPECT_NE(same->find("is the input"), std::string::npos) << *same;
  EXPECT_EQ(text(victim), "precious");
  EXPECT_EQ(text(sequence), "relax,0,0,0,0\n");
  writeTipCsvFile(tipCsvTarget((dir / "tips.csv").string(), sequence), records);
  EXPECT_EQ(readTipCsvFile((dir / "tips.csv").string()).size(), 1u);
  fs::remove_all(dir);
}

TEST(TipRecord, AStepThatIsNotAWholeIntIsMalformed) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "kt_bringup_test_bad_step.csv";
  for (const char* step : {"1e10", "-3e9", "nan", "1.5"}) {
    {
      std::ofstream out(path);
      out << "step,T1_N,T2_N,T3_N,T4_N,x_m,y_m,z_m,converged,label\n"
          << step << ",0,0,0,0,0.600000000,0.000000000,0.000000000,1,relax\n";
    }
    try {
      readTipCsvFile(path.string());
      ADD_FAILURE() << "step " << step << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), path.string() + ":2: malformed record line") << step;
    }
  }
  std::filesystem::remove(path);
}

TEST(TipRecord, TableRowIsReadable) {
  TipRecord r;
  r.step = 3;
  r.command.label = "pull_T1";
  r.command.tension = {5.0, 0.0, 0.0, 0.0};
  r.tip = {0.5, 0.25, 0.0};
  r.converged = true;
  const std::string row = tableRow(r);
  EXPECT_NE(row.find("pull_T1"), std::string::npos) << row;
  EXPECT_NE(row.find("500.000"), std::string::npos) << row;
  EXPECT_NE(row.find("250.000"), std::string::npos) << row;
  EXPECT_NE(row.find("yes"), std::string::npos) << row;
  EXPECT_NE(tableHeader().find("x/mm"), std::string::npos);
}

TEST(ResolvePath, ExpandsHomeAndMakesAbsolute) {
  const char* home = std::getenv("HOME");
  ASSERT_NE(home, nullptr);
  EXPECT_EQ(resolvePath("~/x.csv"), (std::filesystem::weakly_canonical(std::string(home) + "/x.csv")).string());
  EXPECT_EQ(resolvePath("/tmp/a/../b.csv"), "/tmp/b.csv");
  EXPECT_TRUE(std::filesystem::path(resolvePath("rel/out.csv")).is_absolute());
  EXPECT_THROW(resolvePath(""), std::runtime_error);
}
