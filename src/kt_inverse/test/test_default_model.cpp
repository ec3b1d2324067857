// defaultModelFor: the model kt_ik, kt_evaluate and kt_inverse_node run when none is given, for the limb.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/random_weights.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/weights_file.hpp"

using namespace kt_inverse;

namespace {

kt_cosserat_sim::LimbModel limbWithFriction(double mu) {
  kt_cosserat_sim::LimbModel limb;
  limb.tendon_friction = mu;
  return limb;
}

// A small model of `kind` stamped with a limb of tendon friction `mu` (none: no limb recorded).
WeightsFile stamped(ModelKind kind, std::optional<double> mu) {
  GptConfig gpt;
  gpt.block_size = 4;
  gpt.n_layer = 1;
  gpt.n_head = 2;
  gpt.n_embd = 8;
  WeightsFile w = randomWeights(kind, gpt, {}, 5);
  if (mu) {
    kt_cosserat_sim::LimbFile limb;
    limb.model.tendon_friction = *mu;
    w.metadata[kLimbMetadataKey] = kt_cosserat_sim::toLimbYaml(limb);
  }
  return w;
}

// A model folder of its own, $KT_INVERSE_MODEL_DIR while the test runs.
class ModelFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(0, ::mkdir(dir_.c_str(), 0700));
    ::setenv("KT_INVERSE_MODEL_DIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    ::unsetenv("KT_INVERSE_MODEL_DIR");
    for (const std::string& f : files_) std::remove((dir_ + "/" + f).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string add(const std::string& name, const WeightsFile& w) {
    writeWeights(dir_ + "/" + name + ".ktw", w);
    files_.push_back(name + ".ktw");
    return dir_ + "/" + name + ".ktw";
  }
  std::string addText(const std::string& file, const std::string& text) {
    std::FILE* f = std::fopen((dir_ + "/" + file).c_str(), "w");
    if (f) {
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    files_.push_back(file);
    return dir_ + "/" + file;
  }
  const std::string dir_ = "/tmp/test_default_model_" + std::to_string(::getpid());
  std::vector<std::string> files_;
};

}  // namespace

// A frictionless limb runs the variant's paper model, whatever the folder holds (no file is even read: the folder
// here holds none of the paper models).
TEST_F(ModelFolder, AFrictionlessLimbRunsTheVariantsPaperModel) {
  add("kt_stream_mixture_mu02", stamped(ModelKind::kGptStream, 0.2));
  for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    const DefaultModel m = defaultModelFor(kt_cosserat_sim::LimbModel{}, k);
    EXPECT_EQ(shippedModelPath(k), m.path);
    EXPECT_TRUE(m.reason.empty()) << m.reason;
    EXPECT_TRUE(m.exact);
  }
}

// A limb with friction gets the model of its variant trained for that friction; the reason names it and both
// frictions. A damaged file, a model of another variant and a model without a recorded limb are no candidates.
TEST_F(ModelFolder, AFrictionLimbRunsTheModelTrainedForItsFriction) {
  add("kt_stream", stamped(ModelKind::kGptStream, 0.0));
  add("kt_stream_mixture", stamped(ModelKind::kGptStream, 0.0));
  const std::string mu02 = add("kt_stream_mixture_mu02", stamped(ModelKind::kGptStream, 0.2));
  add("kt_stream_unstamped", stamped(ModelKind::kGptStream, std::nullopt));
  add("ffnn", stamped(ModelKind::kFfnn, 0.0));
  const std::string ffnn02 = add("ffnn_mixture_mu02", stamped(ModelKind::kFfnn, 0.2));
  add("ffnn_mixture_mu03", stamped(ModelKind::kGptWindow, 0.3));  // a window model, whatever its name says
  addText("kt_stream_mu03.ktw", "KTWEIGHT damaged");

  const DefaultModel stream = defaultModelFor(limbWithFriction(0.2), ModelKind::kGptStream);
  EXPECT_EQ(mu02, stream.path);
  EXPECT_TRUE(stream.exact);
  EXPECT_EQ("model kt_stream_mixture_mu02 (" + mu02 +
                "), the shipped stream model trained for tendon_friction 0.2, the limb's",
            stream.reason);
  const DefaultModel ffnn = defaultModelFor(limbWithFriction(0.2), ModelKind::kFfnn);
  EXPECT_EQ(ffnn02, ffnn.path);
  EXPECT_TRUE(ffnn.exact);

  // mu 0.3: the nearest (0.2), said to be the nearest; the damaged kt_stream_mu03 and the window model named
  // ffnn_mixture_mu03 are not taken.
  const DefaultModel near = defaultModelFor(limbWithFriction(0.3), ModelKind::kGptStream);
  EXPECT_EQ(mu02, near.path);
  EXPECT_FALSE(near.exact);
  EXPECT_NE(std::string::npos, near.reason.find("trained for tendon_friction 0.2, the nearest to the limb's 0.3"))
      << near.reason;
  EXPECT_EQ(ffnn02, defaultModelFor(limbWithFriction(0.3), ModelKind::kFfnn).path);

  // Nearer to 0 than to 0.2: the frictionless paper model (before kt_stream_mixture, also at 0).
  const DefaultModel small = defaultModelFor(limbWithFriction(0.05), ModelKind::kGptStream);
  EXPECT_EQ(shippedModelPath(ModelKind::kGptStream), small.path);
  EXPECT_FALSE(small.exact);
  EXPECT_NE(std::string::npos, small.reason.find("model kt_stream (")) << small.reason;
}

// No model of the variant records its limb: the paper model, and the reason says why.
TEST_F(ModelFolder, WithoutACandidateThePaperModelRunsAndTheReasonSaysSo) {
  add("kt_window", stamped(ModelKind::kGptWindow, std::nullopt));
  add("kt_stream_mixture_mu02", stamped(ModelKind::kGptStream, 0.2));
  const DefaultModel m = defaultModelFor(limbWithFriction(0.2), ModelKind::kGptWindow);
  EXPECT_EQ(shippedModelPath(ModelKind::kGptWindow), m.path);
  EXPECT_FALSE(m.exact);
  EXPECT_NE(std::string::npos, m.reason.find("no shipped window model in " + dir_ + " records the limb")) << m.reason;
}

// The package's own models: each variant at mu 0.2 runs its *_mixture_mu02 model.
TEST(ShippedModels, EachVariantAtFriction02RunsItsMu02Model) {
  ::unsetenv("KT_INVERSE_MODEL_DIR");
  const std::pair<ModelKind, const char*> expected[] = {{ModelKind::kGptStream, "/kt_stream_mixture_mu02.ktw"},
                                                        {ModelKind::kGptWindow, "/kt_window_mixture_mu02.ktw"},
                                                        {ModelKind::kFfnn, "/ffnn_mixture_mu02.ktw"}};
  for (const auto& [kind, file] : expected) {
    const DefaultModel m = defaultModelFor(limbWithFriction(0.2), kind);
    EXPECT_EQ(shippedModelDir() + file, m.path);
    EXPECT_TRUE(m.exact) << m.reason;
  }
}
