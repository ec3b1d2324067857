// kt_train: the small configuration trains and its test loss falls, the export loads and carries the dataset's limb
// (weights metadata), resume continues (and refuses data of another limb), a dataset without a limb is refused;
// the loss weighted in the basis of pair differences and common modes (tension_loss.hpp).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/weights_file.hpp"
#include "reference_forward.hpp"
#include "tension_loss.hpp"
#include "train_config.hpp"

namespace {

// OpenMP threads that sleep instead of spinning: the test then stays fast when the machine is busy with other work
// (spinning libtorch/OpenBLAS threads on oversubscribed cores slow it down by orders of magnitude).
const std::string kTrain = std::string("OMP_WAIT_POLICY=PASSIVE ") + KT_TRAIN_BINARY;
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

// The runtime on a file kt_train exported equals libtorch's forward of the same file (1e-5 relative, the output
// scale of 1 N as the floor) on `rows` plausible raw inputs: tokens [rows, 14] (GPT) or desired tips [rows, 3].
void expectRuntimeMatchesTorch(const std::string& path, int rows) {
  const kt_inverse::WeightsFile w = kt_inverse::readWeights(path);
  const bool ffnn = w.kind == kt_inverse::ModelKind::kFfnn;
  const int cols = ffnn ? 3 : 14;
  std::vector<float> raw(static_cast<size_t>(rows) * cols);
  for (int n = 0; n < rows; ++n)
    for (int k = 0; k < cols; ++k) {
      const bool tension = !ffnn && k >= 3 && k < 7;
      const bool masked = !ffnn && k >= 10;
      raw[n * cols + k] = masked    ? 0.0f
                          : tension ? 5.0f + 4.0f * std::sin(0.7f * n + k)
                                    : 0.3f * std::cos(0.3f * n + k);
    }
  const std::vector<float> ref = kt_inverse::trainer::torchForward(w, raw, rows);
  auto expectClose = [&](const Eigen::Vector4d& out, int n) {
    for (int i = 0; i < 4; ++i) {
      const double r = ref[n * 4 + i];
      EXPECT_LE(std::abs(out[i] - r), 1e-5 * std::max(1.0, std::abs(r)))
          << path << " row " << n << ": " << out[i] << " vs libtorch " << r;
    }
  };
  if (ffnn) {
    kt_inverse::FfnnRuntime rt(w, path);
    for (int n = 0; n < rows; ++n)
      expectClose(rt.predict(Eigen::Vector3d(raw[n * 3], raw[n * 3 + 1], raw[n * 3 + 2])), n);
  } else {
    kt_inverse::GptRuntime rt(w, path);
    for (int n = 0; n < rows; ++n)
      expectClose(rt.stepToken(Eigen::Map<const kt_inverse::TokenVector>(&raw[n * 14])), n);
  }
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// (width, height) of a PNG file's IHDR chunk; (0, 0) when the file does not start with the PNG signature.
std::pair<unsigned, unsigned> pngSize(const std::string& path) {
  const std::string head = readText(path).substr(0, 24);
  if (head.size() < 24 || head.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || head.compare(12, 4, "IHDR") != 0)
    return {0, 0};
  auto be32 = [&](int at) {
    unsigned v = 0;
    for (int k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(head[at + k]);
    return v;
  };
  return {be32(16), be32(20)};
}

// The limb kt_dataset stored in the file (toLimbYaml text).
std::string datasetLimb(const std::string& path) { return kt_cosserat_sim::cli::readDatasetHdf5(path).limb_yaml; }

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
  static void TearDownTestSuite() {
    if (!::testing::Test::HasFailure()) run("rm -rf " + kDir);  // kept after a failure, for its logs
  }
};

TEST_F(Train, CiSmallTestLossFallsAndExportLoads) {
  const std::string out = kDir + "/ci";
  ASSERT_EQ(run(kTrain + " --config ci_small --data " + kDir + "/data.h5 --out-dir " + out + " > " + out + ".log 2>&1"),
            0);
  auto rows = readCsv(out + "/loss_history.csv");
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows.front()[0], 0.0);
  const double initial = rows.front()[2], last = rows.back()[2];
  EXPECT_LT(last, 0.5 * initial) << "test loss " << initial << " -> " << last;
  // Fig. 4, drawn from the CSV by scripts/kt_plot_loss_history (its own test checks the ink of both series).
  EXPECT_EQ(pngSize(out + "/loss_history.png"), std::make_pair(900u, 600u));
  kt_inverse::WeightsFile w = kt_inverse::readWeights(out + "/ci_small.ktw");
  EXPECT_EQ(w.kind, kt_inverse::ModelKind::kGptWindow);
  EXPECT_EQ(w.gpt.n_layer, 2);
  EXPECT_NO_THROW(kt_inverse::validateTensors(w, out + "/ci_small.ktw"));
  expectRuntimeMatchesTorch(out + "/ci_small.ktw", 25);
  // The metadata: the dataset's limb (its 9-node solver included), the configuration, the data.
  const std::string limb = datasetLimb(kDir + "/data.h5");
  ASSERT_FALSE(limb.empty());
  EXPECT_EQ(w.version, 2u);
  ASSERT_TRUE(w.metadata.count(kt_inverse::kLimbMetadataKey));
  EXPECT_EQ(w.metadata.at(kt_inverse::kLimbMetadataKey), limb);
  EXPECT_EQ(kt_cosserat_sim::parseLimbYaml(limb, "metadata").solver.nodes, 9);
  EXPECT_EQ(w.metadata.at("limb_source"), "dataset " + kDir + "/data.h5");
  EXPECT_EQ(w.metadata.at("created_by"), "kt_train --config ci_small");
  EXPECT_EQ(w.metadata.at("dataset"), kDir + "/data.h5");
  EXPECT_EQ(w.metadata.at("dataset_episodes"), "40");
  const kt_inverse::trainer::TrainConfig config =
      kt_inverse::trainer::parseTrainConfig(w.metadata.at("training_config"), "metadata");
  EXPECT_EQ(config.n_layer, 2);
  EXPECT_EQ(config.lr, 3e-3);
  EXPECT_EQ(config.window_stride, 5);
  std::ifstream log(out + ".log");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("libtorch threads 2"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("BLAS"), std::string::npos);
}

TEST_F(Train, ResumeContinuesTheEpochCount) {
  const std::string out = kDir + "/resume";
  const std::string base =
      kTrain + " --config ci_small --set epochs=3 --set n_layer=1 --data " + kDir + "/data.h5 --out-dir " + out;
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
  EXPECT_EQ(kt_inverse::readWeights(out + "/ci_small.ktw").metadata.at(kt_inverse::kLimbMetadataKey),
            datasetLimb(kDir + "/data.h5"));
}

// A checkpoint records the limb of its data: resuming on data of another limb is refused, naming what differs.
TEST_F(Train, ResumeOnDataOfAnotherLimbFails) {
  const std::string out = kDir + "/other_limb", other = kDir + "/other_limb.h5";
  ASSERT_EQ(run(std::string(KT_DATASET_BINARY) + " --mode walk --step 0.5 --episodes 40 --steps 76 --nodes 9 " +
                "--seed 5 --gravity 9.0 --quiet --out " + other + " > /dev/null 2>&1"),
            0);
  const std::string base = kTrain + " --config ci_small --set epochs=2 --set n_layer=1 --out-dir " + out;
  ASSERT_EQ(run(base + " --data " + kDir + "/data.h5 --epochs-this-run 1 > /dev/null 2>&1"), 0);
  EXPECT_EQ(run(base + " --data " + other + " --resume > " + out + ".log 2>&1"), 1);
  const std::string said = readText(out + ".log");
  EXPECT_NE(said.find("cannot resume: the checkpoint was trained on data of another limb than " + other),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("environment/gravity: 9.81 (checkpoint) vs 9 (dataset)"), std::string::npos) << said;
}

// A dataset without its limb (a file of format 3 or older, or here /limb_yaml removed) is refused before anything is
// written: the reader (format 4) reads the limb from the /limb_yaml dataset only.
TEST_F(Train, ADatasetWithoutALimbIsRefusedBeforeTraining) {
  const std::string data = kDir + "/no_limb.h5", out = kDir + "/no_limb";
  ASSERT_EQ(run("cp " + kDir + "/data.h5 " + data + " && /usr/bin/python3 -c \"import h5py; f = h5py.File('" + data +
                "', 'a'); del f['limb_yaml']; f.close()\""),
            0);
  EXPECT_EQ(run(kTrain + " --config ci_small --set epochs=1 --set n_layer=1 --data " + data + " --out-dir " + out +
                " > " + out + ".log 2>&1"),
            1);
  const std::string said = readText(out + ".log");
  EXPECT_NE(said.find(data + ": no /limb_yaml"), std::string::npos) << said;
  EXPECT_EQ(said.find("epoch 0/"), std::string::npos) << said;
  EXPECT_NE(::access((out + "/ci_small.ktw").c_str(), F_OK), 0);
  EXPECT_NE(::access((out + "/loss_history.csv").c_str(), F_OK), 0);
}

TEST_F(Train, AnEpochCountThatIsNotAPositiveWholeNumberIsRefused) {
  const std::string out = kDir + "/bad_epochs";
  for (const std::string bad : {"3abc", "0", "-1", "1.5", "", "99999999999"}) {
    EXPECT_EQ(run(kTrain + " --config ci_small --data " + kDir + "/data.h5 --out-dir " + out + " --epochs-this-run '" +
                  bad + "' > " + out + ".log 2>&1"),
              1)
        << bad;
    const std::string said = readText(out + ".log");
    EXPECT_NE(said.find("--epochs-this-run must be a positive whole number"), std::string::npos) << bad << ": " << said;
    EXPECT_NE(::access(out.c_str(), F_OK), 0) << bad;
  }
}

TEST_F(Train, ResumeWithADifferentArchitectureFails) {
  const std::string out = kDir + "/mismatch";
  const std::string base =
      kTrain + " --config ci_small --set epochs=2 --set n_layer=1 --data " + kDir + "/data.h5 --out-dir " + out;
  ASSERT_EQ(run(base + " --epochs-this-run 1 > /dev/null 2>&1"), 0);
  EXPECT_EQ(run(base + " --set n_embd=16 --resume > " + out + ".log 2>&1"), 1);
}

// The outputs are checked before training; an earlier run's files are replaced only with --resume or
// --force, a device or the dataset never.
TEST_F(Train, RefusesAnEarlierRunsFilesADeviceAndTheDatasetBeforeTraining) {
  const std::string out = kDir + "/earlier", log = kDir + "/earlier.log";
  run("mkdir -p " + out + " && echo old > " + out + "/checkpoint.pt");
  const auto said = [&] {
    std::ifstream in(log);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string base =
      kTrain + " --config ci_small --set epochs=1 --set n_layer=1 --data " + kDir + "/data.h5 --out-dir " + out;
  EXPECT_EQ(run(base + " > " + log + " 2>&1"), 1);
  EXPECT_NE(said().find("checkpoint.pt exists (use --force to replace it)"), std::string::npos) << said();
  EXPECT_EQ(said().find("epoch"), std::string::npos) << "refused before training: " << said();
  std::ifstream checkpoint(out + "/checkpoint.pt");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(checkpoint), {}), "old\n");
  EXPECT_EQ(run(base + " --force --weights /dev/null > " + log + " 2>&1"), 1);
  EXPECT_NE(said().find("/dev/null is a character device"), std::string::npos) << said();
  EXPECT_EQ(run(base + " --force --weights " + kDir + "/data.h5 > " + log + " 2>&1"), 1);
  EXPECT_NE(said().find("is the input"), std::string::npos) << said();
  EXPECT_EQ(run(base + " --force > " + log + " 2>&1"), 0) << said();
}

// No output goes through a symbolic link or onto an input. Links planted at the fixed temporary names of earlier
// versions (PATH.tmp) leave the file they name as it was; a dataset named like such a temporary is not deleted; a
// weights path that is a link, the configuration file or another output is refused before training; a normal run
// still works after each.
TEST_F(Train, NeverWritesThroughALinkOrOntoAnInput) {
  const std::string dir = kDir + "/links", victim = dir + "/victim.txt", log = dir + ".log";
  ASSERT_EQ(run("mkdir -p " + dir + "/o && echo precious > " + victim), 0);
  for (const char* name : {"/w.ktw.tmp", "/o/checkpoint.pt.tmp", "/o/loss_history.csv.tmp", "/o/loss_history.png.tmp"})
    ASSERT_EQ(::symlink(victim.c_str(), (dir + name).c_str()), 0) << name;
  const std::string ffnn = kTrain + " --config ffnn --set epochs=1 --set hidden=8";
  ASSERT_EQ(
      run(ffnn + " --data " + kDir + "/data.h5 --out-dir " + dir + "/o --weights " + dir + "/w.ktw > " + log + " 2>&1"),
      0)
      << readText(log);
  EXPECT_EQ(readText(victim), "precious\n");
  struct stat st {};
  ASSERT_EQ(::lstat((dir + "/w.ktw").c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  EXPECT_EQ(kt_inverse::readWeights(dir + "/w.ktw").kind, kt_inverse::ModelKind::kFfnn);
  ASSERT_EQ(::lstat((dir + "/w.ktw.tmp").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));

  const std::string dataset = readText(kDir + "/data.h5");
  ASSERT_EQ(run("cp " + kDir + "/data.h5 " + dir + "/w2.ktw.tmp"), 0);
  ASSERT_EQ(run(ffnn + " --data " + dir + "/w2.ktw.tmp --out-dir " + dir + "/o2 --weights " + dir + "/w2.ktw > " + log +
                " 2>&1"),
            0)
      << readText(log);
  EXPECT_EQ(readText(dir + "/w2.ktw.tmp"), dataset);
  EXPECT_EQ(kt_inverse::readWeights(dir + "/w2.ktw").kind, kt_inverse::ModelKind::kFfnn);

  ASSERT_EQ(::symlink(victim.c_str(), (dir + "/link.ktw").c_str()), 0);
  std::ofstream(dir + "/tiny.yaml") << "model: ffnn\nhidden: 8\nepochs: 1\n";
  const std::string base = kTrain + " --config " + dir + "/tiny.yaml --data " + kDir + "/data.h5 --out-dir " + dir +
                           "/o3 --force --weights ";
  for (const auto& [weights, refusal] : std::vector<std::pair<std::string, std::string>>{
           {dir + "/link.ktw", dir + "/link.ktw is a symbolic link; refusing"},
           {dir + "/o3/loss_history.csv",
            "the outputs " + dir + "/o3/loss_history.csv and " + dir + "/o3/loss_history.csv are the same file"},
           {dir + "/tiny.yaml", dir + "/tiny.yaml is the input " + dir + "/tiny.yaml"}}) {
    EXPECT_EQ(run(base + weights + " > " + log + " 2>&1"), 1) << weights;
    const std::string said = readText(log);
    EXPECT_NE(said.find(refusal), std::string::npos) << said;
    EXPECT_EQ(said.find("epoch"), std::string::npos) << "refused before training: " << said;
  }
  EXPECT_EQ(readText(victim), "precious\n");
  EXPECT_EQ(readText(dir + "/tiny.yaml"), "model: ffnn\nhidden: 8\nepochs: 1\n");
  ASSERT_EQ(::lstat((dir + "/link.ktw").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(run(base + dir + "/o3/tiny.ktw > " + log + " 2>&1"), 0) << readText(log);
  EXPECT_EQ(kt_inverse::readWeights(dir + "/o3/tiny.ktw").kind, kt_inverse::ModelKind::kFfnn);
}

// Without matplotlib the figure is not drawn: kt_train says so and exits 1, the training's files are written; a
// --resume of the finished run then draws it.
TEST_F(Train, AFigureNotDrawnKeepsTheTrainingsFiles) {
  const std::string dir = kDir + "/nofigure", log = kDir + "/nofigure.log";
  ASSERT_EQ(run("mkdir -p " + dir + "/fake/matplotlib"), 0);
  std::ofstream(dir + "/fake/matplotlib/__init__.py") << "raise ImportError(\"No module named 'matplotlib'\")\n";
  const char* path = std::getenv("PYTHONPATH");
  const std::string train =
      kTrain + " --config ffnn --set epochs=1 --set hidden=8 --data " + kDir + "/data.h5 --out-dir " + dir + "/o";
  ASSERT_EQ(run("PYTHONPATH=" + dir + "/fake:" + (path ? path : "") + " " + train + " > " + log + " 2>&1"), 1);
  const std::string said = readText(log);
  EXPECT_NE(said.find("kt_train: " + dir + "/o/loss_history.png not drawn: "), std::string::npos) << said;
  EXPECT_NE(said.find("cannot import matplotlib"), std::string::npos) << said;
  EXPECT_NE(said.find("(the weights and the checkpoint are written)"), std::string::npos) << said;
  EXPECT_EQ(kt_inverse::readWeights(dir + "/o/ffnn.ktw").kind, kt_inverse::ModelKind::kFfnn);
  EXPECT_EQ(readCsv(dir + "/o/loss_history.csv").size(), 2u);
  EXPECT_NE(::access((dir + "/o/loss_history.png").c_str(), F_OK), 0);
  ASSERT_EQ(run(train + " --resume > " + log + " 2>&1"), 0) << readText(log);
  EXPECT_EQ(pngSize(dir + "/o/loss_history.png"), std::make_pair(900u, 600u));
}

TEST_F(Train, StreamAndFfnnTrainExportAndMatchTheRuntime) {
  const std::string data = " --data " + kDir + "/data.h5";
  ASSERT_EQ(run(kTrain + " --config ci_small --set model=stream --set seq_len=50 --set epochs=3" + data +
                " --out-dir " + kDir + "/stream > " + kDir + "/stream.log 2>&1"),
            0);
  EXPECT_EQ(kt_inverse::readWeights(kDir + "/stream/ci_small.ktw").kind, kt_inverse::ModelKind::kGptStream);
  expectRuntimeMatchesTorch(kDir + "/stream/ci_small.ktw", 60);
  ASSERT_EQ(run(kTrain + " --config ffnn --set epochs=3" + data + " --out-dir " + kDir + "/ffnn > " + kDir +
                "/ffnn.log 2>&1"),
            0);
  auto rows = readCsv(kDir + "/ffnn/loss_history.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_LT(rows.back()[2], rows.front()[2]);
  EXPECT_EQ(kt_inverse::readWeights(kDir + "/ffnn/ffnn.ktw").kind, kt_inverse::ModelKind::kFfnn);
  expectRuntimeMatchesTorch(kDir + "/ffnn/ffnn.ktw", 50);
}

// A loss's value and its gradient with respect to the prediction.
std::pair<torch::Tensor, torch::Tensor> lossAndGradient(const torch::Tensor& prediction, const torch::Tensor& target,
                                                        double pair_weight, double common_weight) {
  torch::Tensor p = prediction.detach().clone().requires_grad_(true);
  torch::Tensor loss = kt_inverse::trainer::tensionLoss(p, target, pair_weight, common_weight);
  loss.backward();
  return {loss.detach(), p.grad().detach()};
}

// A residual of every position made only of pair differences (e1 = -e3, e2 = -e4) or only of common modes.
torch::Tensor pairResidual(const torch::Tensor& a, const torch::Tensor& b) { return torch::stack({a, b, -a, -b}, -1); }
torch::Tensor commonResidual(const torch::Tensor& a, const torch::Tensor& b) { return torch::stack({a, b, a, b}, -1); }

TEST(TensionLoss, DefaultWeightsAreThePlainMseBitForBit) {
  torch::manual_seed(3);
  const torch::Tensor prediction = torch::randn({3, 7, 4}), target = torch::randn({3, 7, 4});
  const auto [loss, grad] = lossAndGradient(prediction, target, 1.0, 1.0);
  torch::Tensor p = prediction.clone().requires_grad_(true);
  torch::Tensor mse = torch::mse_loss(p, target);
  mse.backward();
  EXPECT_TRUE(torch::equal(loss, mse.detach())) << loss.item<double>() << " vs " << mse.item<double>();
  EXPECT_TRUE(torch::equal(grad, p.grad()));
  // The weighted form with equal weights w is w times the MSE (the basis is a rotation), to float rounding.
  const auto [twice, twice_grad] = lossAndGradient(prediction, target, 2.0, 2.0);
  EXPECT_NEAR(twice.item<double>(), 2.0 * mse.item<double>(), 1e-6 * mse.item<double>());
  EXPECT_TRUE(torch::allclose(twice_grad, 2.0 * p.grad(), 1e-5, 1e-7));
}

TEST(TensionLoss, WeightsScaleThePairDifferencesAndTheCommonModesApart) {
  torch::manual_seed(4);
  const torch::Tensor target = torch::randn({5, 6, 4});
  const torch::Tensor a = torch::randn({5, 6}), b = torch::randn({5, 6});
  for (const torch::Tensor& pair : {pairResidual(a, b), commonResidual(a, b)}) {
    const bool is_pair = torch::equal(pair, pairResidual(a, b));
    const torch::Tensor prediction = target + pair;
    const auto [plain, plain_grad] = lossAndGradient(prediction, target, 1.0, 1.0);
    const auto [loss, grad] = lossAndGradient(prediction, target, 4.0, 0.5);
    const double scale = is_pair ? 4.0 : 0.5;  // the residual is all in one group: that group's weight
    EXPECT_NEAR(loss.item<double>(), scale * plain.item<double>(), 1e-6 * scale * plain.item<double>())
        << (is_pair ? "pair" : "common");
    EXPECT_TRUE(torch::allclose(grad, scale * plain_grad, 1e-5, 1e-8)) << (is_pair ? "pair" : "common");
  }
  // A weight of 0 leaves that group out: no loss and no gradient from a pure common-mode error (but for the float
  // rounding of target + residual - target).
  const torch::Tensor common_only = target + commonResidual(a, b);
  const auto [zero, zero_grad] = lossAndGradient(common_only, target, 1.0, 0.0);
  const auto [common_plain, common_plain_grad] = lossAndGradient(common_only, target, 1.0, 1.0);
  EXPECT_LT(zero.item<double>(), 1e-9 * common_plain.item<double>());
  EXPECT_LT(zero_grad.abs().max().item<double>(), 1e-5 * common_plain_grad.abs().max().item<double>());
  // A mixed residual: the gradient of e1 is [2 wp (e1 - e3) + 2 wc (e1 + e3)] / (8 positions).
  const torch::Tensor e = torch::randn({5, 6, 4});
  const auto [mixed, mixed_grad] = lossAndGradient(target + e, target, 3.0, 0.25);
  const torch::Tensor expected =
      (2.0 * 3.0 * (e.select(-1, 0) - e.select(-1, 2)) + 2.0 * 0.25 * (e.select(-1, 0) + e.select(-1, 2))) / (8.0 * 30);
  EXPECT_TRUE(torch::allclose(mixed_grad.select(-1, 0), expected, 1e-5, 1e-9));
  EXPECT_GT(mixed.item<double>(), 0.0);
}

TEST(TensionLoss, ConfigurationKeysAreCheckedAndRoundTrip) {
  using kt_inverse::trainer::parseTrainConfig;
  const kt_inverse::trainer::TrainConfig defaults = parseTrainConfig("model: ffnn\n", "t");
  EXPECT_EQ(defaults.loss_pair_weight, 1.0);
  EXPECT_EQ(defaults.loss_common_weight, 1.0);
  EXPECT_FALSE(kt_inverse::trainer::weightedLoss(defaults));
  const kt_inverse::trainer::TrainConfig c =
      parseTrainConfig("model: ffnn\nloss_pair_weight: 1.6\nloss_common_weight: 0.4\n", "t");
  EXPECT_TRUE(kt_inverse::trainer::weightedLoss(c));
  const kt_inverse::trainer::TrainConfig back = parseTrainConfig(kt_inverse::trainer::toConfigText(c), "metadata");
  EXPECT_EQ(back.loss_pair_weight, 1.6);
  EXPECT_EQ(back.loss_common_weight, 0.4);
  for (const char* bad :
       {"loss_pair_weight: -1\n", "loss_common_weight: nan\n", "loss_pair_weight: inf\n", "loss_common_weight: 1e300\n",
        "loss_pair_weight: 1000.5\n", "loss_pair_weight: 0\nloss_common_weight: 0\n", "loss_pair_weight: 2x\n"}) {
    EXPECT_THROW(parseTrainConfig(std::string("model: ffnn\n") + bad, "t"), std::runtime_error) << bad;
  }
}

// The shipped configurations are YAML and load with their keys (values of the former key = value files).
TEST(TrainConfig, ShippedConfigurationsLoad) {
  using kt_inverse::trainer::loadTrainConfig;
  using kt_inverse::trainer::resolveConfigPath;
  const std::string dir = KT_TRAIN_CONFIG_DIR;
  EXPECT_EQ(resolveConfigPath("ci_small", dir), dir + "/ci_small.yaml");
  EXPECT_EQ(resolveConfigPath("mine.yaml", dir), "mine.yaml");
  const kt_inverse::trainer::TrainConfig ci = loadTrainConfig(resolveConfigPath("ci_small", dir));
  EXPECT_EQ(ci.name, "ci_small");
  EXPECT_EQ(ci.model, "window");
  EXPECT_EQ(ci.n_layer, 2);
  EXPECT_EQ(ci.n_embd, 32);
  EXPECT_EQ(ci.window_stride, 5);
  EXPECT_EQ(ci.epochs, 15);
  EXPECT_EQ(ci.lr, 3e-3);
  EXPECT_EQ(ci.weight_decay, 0.01);
  const kt_inverse::trainer::TrainConfig ffnn = loadTrainConfig(resolveConfigPath("ffnn", dir));
  EXPECT_EQ(ffnn.model, "ffnn");
  EXPECT_EQ(ffnn.hidden, 256);
  EXPECT_EQ(ffnn.beta2, 0.999);
  EXPECT_EQ(ffnn.grad_clip, 0.0);
  const kt_inverse::trainer::TrainConfig stream = loadTrainConfig(resolveConfigPath("mixture_stream", dir));
  EXPECT_EQ(stream.model, "stream");
  EXPECT_EQ(stream.batch_size, 4);
  EXPECT_EQ(stream.threads, 1);
  for (const char* name : {"paper_window", "paper_stream"}) {
    const kt_inverse::trainer::TrainConfig paper = loadTrainConfig(resolveConfigPath(name, dir));
    EXPECT_EQ(paper.n_layer, 12) << name;
    EXPECT_EQ(paper.n_head, 8) << name;
    EXPECT_EQ(paper.n_embd, 128) << name;
    EXPECT_EQ(paper.epochs, 200) << name;
  }
}

// Every key sets its field, and the metadata text (toConfigText) gives the same configuration back.
TEST(TrainConfig, EveryKeySetsItsFieldAndRoundTrips) {
  using kt_inverse::trainer::parseTrainConfig;
  const kt_inverse::trainer::TrainConfig c = parseTrainConfig(
      "model: stream\nn_layer: 3\nn_head: 4\nn_embd: 48\nblock_size: 7\nseq_len: 9\nwindow_stride: 2\nhidden: 5\n"
      "epochs: 6\nbatch_size: 11\nlr: 0.1\nmin_lr: 0.01\nwarmup_fraction: 0.3\nweight_decay: 0.2\nbeta1: 0.8\n"
      "beta2: 0.7\ngrad_clip: 0.5\nloss_pair_weight: 2.5\nloss_common_weight: 0.25\nmax_train_episodes: 12\n"
      "max_train_windows: 13\nseed: 14\nthreads: 3\n",
      "t");
  for (const kt_inverse::trainer::TrainConfig& k : {c, parseTrainConfig(toConfigText(c), "metadata")}) {
    EXPECT_EQ(k.model, "stream");
    EXPECT_EQ(std::vector<int>({k.n_layer, k.n_head, k.n_embd, k.block_size, k.seq_len, k.window_stride, k.hidden,
                                k.epochs, k.batch_size, k.max_train_episodes, k.max_train_windows, k.threads}),
              std::vector<int>({3, 4, 48, 7, 9, 2, 5, 6, 11, 12, 13, 3}));
    EXPECT_EQ(std::vector<double>({k.lr, k.min_lr, k.warmup_fraction, k.weight_decay, k.beta1, k.beta2, k.grad_clip,
                                   k.loss_pair_weight, k.loss_common_weight}),
              std::vector<double>({0.1, 0.01, 0.3, 0.2, 0.8, 0.7, 0.5, 2.5, 0.25}));
    EXPECT_EQ(k.seed, 14u);
  }
}

// What a configuration may not be: each refusal names the origin, the line and the key where there is one; after
// a refusal a good text still gives its values.
TEST(TrainConfig, MalformedOrCraftedYamlIsRefusedClearly) {
  using kt_inverse::trainer::parseTrainConfig;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"model: ffnn\nhidden: [8, 16]\n", "t:2: hidden must be one value, not a list"},
      {"model: ffnn\nepochs: {a: 1}\n", "t:2: epochs must be one value, not a map"},
      {"model: ffnn\nepochs:\n", "t:2: epochs has no value"},
      {"model: ffnn\nhidden: 8\nhidden: 16\n", "t:3: duplicate key 'hidden'"},
      {"- model\n- ffnn\n", "t:1: expected a map of key: value lines, found a list"},
      {"model = ffnn\n", "t:1: expected a map of key: value lines, found 'model = ffnn'"},
      {",\n", "t:1: expected a map of key: value lines, found no value"},
      {"model: ffnn\n---\nepochs: 3\n", "t: holds more than one YAML document"},
      {"model: [ffnn\n", "t:2: malformed YAML: end of sequence flow not found"},
      {"model: ffnn\nepochs: \"3\n", "t:2: epochs: not a number: '3 '"},
      {"model: ffnn\nepochs: *nothing\n", "t:2: malformed YAML: the referenced anchor is not defined"},
      {"model: ffnn\n\nbogus: 1\n", "t:3: unknown key 'bogus'"},
      {"model: ffnn\nepochs: 1.5\n", "t:2: epochs: not a number: '1.5'"},
      {"model: ffnn\nlr: 3e-4x\n", "t:2: lr: not a number: '3e-4x'"},
      {"model: ffnn\nepochs: -1\n", "t:2: epochs must be >= 0"},
      {"model: gpt\n", "t:1: model must be window, stream or ffnn, not 'gpt'"},
      {"? [a, b]\n: 1\n", "t:1: a key must be a name, not a list"},
      {std::string(60000, '['), "t:1: malformed YAML"},
      {std::string(100000, '['), "t: more than 65536 bytes"},
      {"model: ffnn\n" + std::string(70000, '#') + "\n", "t: more than 65536 bytes"},
  };
  for (const auto& [text, message] : cases) {
    try {
      parseTrainConfig(text, "t");
      ADD_FAILURE() << "accepted: " << text.substr(0, 80);
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0u) << e.what() << " for " << text.substr(0, 80);
    }
  }
  const kt_inverse::trainer::TrainConfig good = parseTrainConfig("model: ffnn  # a comment\nhidden: 8\n", "t");
  EXPECT_EQ(good.hidden, 8);
  // Comments only, or nothing: the defaults, as before.
  EXPECT_EQ(parseTrainConfig("# nothing\n\n", "t").model, "window");
  EXPECT_EQ(parseTrainConfig("", "t").n_layer, 12);
  // Quoted scalars are values like any other.
  EXPECT_EQ(parseTrainConfig("model: \"ffnn\"\nlr: '1e-3'\n", "t").lr, 1e-3);
}

// A file that is not a regular file is refused before it is read (a FIFO would block, a device fill the memory).
// An installed kt_train (<prefix>/lib/kt_inverse/kt_train) takes a configuration name from the install space's
// share/kt_inverse/config/train/, not from the source folder it was built in.
TEST(TrainConfig, AnInstalledKtTrainReadsTheInstalledConfigurations) {
  const std::string prefix = kDir + "/installed";
  ASSERT_EQ(run("mkdir -p " + prefix + "/lib/kt_inverse " + prefix + "/share/kt_inverse/config/train && cp " +
                std::string(KT_TRAIN_BINARY) + " " + prefix + "/lib/kt_inverse/kt_train"),
            0);
  std::ofstream(prefix + "/share/kt_inverse/config/train/ci_small.yaml") << "installed_only_key: 1\n";
  const std::string log = prefix + "/run.log";
  EXPECT_EQ(run(prefix + "/lib/kt_inverse/kt_train --config ci_small --data " + kDir + "/none.h5 --out-dir " + prefix +
                "/out > " + log + " 2>&1"),
            1);
  const std::string said = readText(log);
  EXPECT_NE(said.find("/share/kt_inverse/config/train/ci_small.yaml:1: unknown key 'installed_only_key'"),
            std::string::npos)
      << said;
}

TEST(TrainConfig, OnlyRegularFilesAreRead) {
  using kt_inverse::trainer::loadTrainConfig;
  const std::string dir = kDir + "_config";
  ASSERT_EQ(run("rm -rf " + dir + " && mkdir -p " + dir), 0);
  ASSERT_EQ(::mkfifo((dir + "/fifo.yaml").c_str(), 0600), 0);
  for (const auto& [path, message] : std::vector<std::pair<std::string, std::string>>{
           {dir + "/fifo.yaml", "cannot read configuration " + dir + "/fifo.yaml: not a regular file"},
           {"/dev/zero", "cannot read configuration /dev/zero: not a regular file"},
           {dir, "cannot read configuration " + dir + ": not a regular file"},
           {dir + "/none.yaml", "cannot read configuration " + dir + "/none.yaml: No such file or directory"}}) {
    try {
      loadTrainConfig(path);
      ADD_FAILURE() << "read " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  std::ofstream(dir + "/bad.yaml") << "model: ffnn\nhidden: [8]\n";
  EXPECT_THROW(
      {
        try {
          loadTrainConfig(dir + "/bad.yaml");
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), (dir + "/bad.yaml:2: hidden must be one value, not a list").c_str());
          throw;
        }
      },
      std::runtime_error);
  std::ofstream(dir + "/tiny.yaml") << "model: ffnn\nhidden: 8\n";
  EXPECT_EQ(loadTrainConfig(dir + "/tiny.yaml").name, "tiny");
  run("rm -rf " + dir);
}

// A tiny training run with the weighted loss: it trains, says its plain test MSE, records its weights in the
// configuration metadata, exports a file of the same tensors as the plain loss's, and its losses differ from it.
TEST_F(Train, APairWeightedLossTrainsAndExportsTheSameFormat) {
  const std::string base = kTrain + " --config ci_small --set epochs=3 --data " + kDir + "/data.h5 --out-dir ";
  const std::string plain = kDir + "/loss_plain", weighted = kDir + "/loss_weighted";
  ASSERT_EQ(run(base + plain + " > " + plain + ".log 2>&1"), 0) << readText(plain + ".log");
  ASSERT_EQ(run(base + weighted + " --set loss_pair_weight=4 --set loss_common_weight=0.5 > " + weighted + ".log 2>&1"),
            0)
      << readText(weighted + ".log");
  const auto plain_rows = readCsv(plain + "/loss_history.csv"), rows = readCsv(weighted + "/loss_history.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_LT(rows.back()[2], 0.5 * rows.front()[2]);
  EXPECT_NE(rows.back()[2], plain_rows.back()[2]);
  const std::string log = readText(weighted + ".log");
  EXPECT_NE(log.find("loss_pair_weight=4 loss_common_weight=0.5"), std::string::npos) << log;
  EXPECT_NE(log.find("(test mse "), std::string::npos) << log;
  EXPECT_EQ(readText(plain + ".log").find("test mse"), std::string::npos);
  const kt_inverse::WeightsFile w = kt_inverse::readWeights(weighted + "/ci_small.ktw");
  const kt_inverse::WeightsFile p = kt_inverse::readWeights(plain + "/ci_small.ktw");
  EXPECT_EQ(w.version, p.version);
  ASSERT_EQ(w.tensors.size(), p.tensors.size());
  for (size_t k = 0; k < p.tensors.size(); ++k) {
    EXPECT_EQ(w.tensors[k].name, p.tensors[k].name);
    EXPECT_EQ(w.tensors[k].shape, p.tensors[k].shape) << p.tensors[k].name;
  }
  const kt_inverse::trainer::TrainConfig config =
      kt_inverse::trainer::parseTrainConfig(w.metadata.at("training_config"), "metadata");
  EXPECT_EQ(config.loss_pair_weight, 4.0);
  EXPECT_EQ(config.loss_common_weight, 0.5);
  // Both weights 0 only after the overrides: refused before training, nothing written.
  const std::string refused = kDir + "/loss_refused";
  EXPECT_EQ(run(base + refused + " --set loss_pair_weight=0 --set loss_common_weight=0 > " + refused + ".log 2>&1"), 1);
  EXPECT_NE(readText(refused + ".log").find("both 0"), std::string::npos) << readText(refused + ".log");
  EXPECT_NE(::access((refused + "/loss_history.csv").c_str(), F_OK), 0);
}

}  // namespace
