// kt_train: the small configuration trains and its test loss falls, the export loads, resume continues.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "kt_inverse/weights_file.hpp"

namespace {

const std::string kDir = "/tmp/kt_test_train_" + std::to_string(::getpid());

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

class Train : public ::testing::Test {
 protected:
  // 40 episodes of a bounded random walk of the tensions (32 train, 8 test), a coarse 9-node rod: under a second.
  static void SetUpTestSuite() {
    run("rm -rf " + kDir + " && mkdir -p " + kDir);
    ASSERT_EQ(run(std::string(KT_DATASET_BINARY) +
                  " --mode walk --step 0.5 --episodes 40 --steps 76 --nodes 9 --seed 5 --quiet --out " + kDir +
                  "/data.h5 > " + kDir + "/dataset.log 2>&1"),
              0);
  }
};

TEST_F(Train, CiSmallTestLossFallsAndExportLoads) {
  const std::string out = kDir + "/ci";
  ASSERT_EQ(run(std::string(KT_TRAIN_BINARY) + " --config ci_small --data " + kDir + "/data.h5 --out-dir " + out +
                " > " + out + ".log 2>&1"),
            0);
  auto rows = readCsv(out + "/loss_history.csv");
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows.front()[0], 0.0);
  const double initial = rows.front()[2], last = rows.back()[2];
  EXPECT_LT(last, 0.5 * initial) << "test loss " << initial << " -> " << last;
  kt_inverse::WeightsFile w = kt_inverse::readWeights(out + "/ci_small.ktw");
  EXPECT_EQ(w.kind, kt_inverse::ModelKind::kGptWindow);
  EXPECT_EQ(w.gpt.n_layer, 2);
  EXPECT_NO_THROW(kt_inverse::validateTensors(w, out + "/ci_small.ktw"));
  std::ifstream log(out + ".log");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("libtorch threads 2"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("BLAS"), std::string::npos);
}

TEST_F(Train, ResumeContinuesTheEpochCount) {
  const std::string out = kDir + "/resume";
  const std::string base = std::string(KT_TRAIN_BINARY) + " --config ci_small --set epochs=3 --set n_layer=1 --data " +
                           kDir + "/data.h5 --out-dir " + out;
  ASSERT_EQ(run(base + " --epochs-this-run 2 > " + out + ".log1 2>&1"), 0);
  EXPECT_EQ(readCsv(out + "/loss_history.csv").size(), 3u);  // epochs 0, 1, 2
  ASSERT_EQ(run(base + " --resume > " + out + ".log2 2>&1"), 0);
  auto rows = readCsv(out + "/loss_history.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(rows[k][0], static_cast<double>(k));
  std::ifstream log(out + ".log2");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("resumed"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("epoch 3/3"), std::string::npos) << ss.str();
  EXPECT_EQ(ss.str().find("epoch 1/3"), std::string::npos) << ss.str();
}

TEST_F(Train, ResumeWithADifferentArchitectureFails) {
  const std::string out = kDir + "/mismatch";
  const std::string base = std::string(KT_TRAIN_BINARY) + " --config ci_small --set epochs=2 --set n_layer=1 --data " +
                           kDir + "/data.h5 --out-dir " + out;
  ASSERT_EQ(run(base + " --epochs-this-run 1 > /dev/null 2>&1"), 0);
  EXPECT_EQ(run(base + " --set n_embd=16 --resume > " + out + ".log 2>&1"), 1);
}

}  // namespace
