// kt_weights_info as a process: the report of a version 2 file with a limb and of a version 1 file, --set-limb (the
// tensors kept byte for byte, the limb replaced) and its refusals; and the shipped models: stamped with
// kt_cosserat_sim/config/limb.yaml's limb, their tensors those of the version 1 files they were stamped from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/random_weights.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/weights_file.hpp"
#include "kt_common/testing/run_process.hpp"

using namespace kt_inverse;

namespace {

const std::string kInfo = KT_WEIGHTS_INFO_BINARY;
const std::string kDir = ::testing::TempDir() + "kt_weights_info_" + std::to_string(::getpid());

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

WeightsFile randomFfnn() {
  FfnnConfig ffnn;
  ffnn.hidden = 8;
  return randomWeights(ModelKind::kFfnn, GptConfig{}, ffnn, 3);
}

// A limb file: the default limb with Young's modulus 84 kPa (x 1.2).
std::string stiffLimbFile() {
  kt_cosserat_sim::LimbFile limb;
  limb.model.material.youngs_modulus = 84000.0;
  const std::string path = kDir + "/stiff_limb.yaml";
  std::ofstream(path) << kt_cosserat_sim::toLimbYaml(limb);
  return path;
}

class WeightsInfo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ASSERT_EQ(std::system(("mkdir -p " + kDir).c_str()), 0); }
  static void TearDownTestSuite() {
    if (!::testing::Test::HasFailure()) std::system(("rm -rf " + kDir).c_str());
  }
};

TEST_F(WeightsInfo, ReportsAVersion2FileWithItsLimb) {
  WeightsFile w = randomFfnn();
  kt_cosserat_sim::LimbFile limb;
  limb.model.material.youngs_modulus = 84000.0;
  w.metadata = {{kLimbMetadataKey, kt_cosserat_sim::toLimbYaml(limb)}, {"created_by", "kt_train --config ffnn"}};
  const std::string p = kDir + "/v2.ktw";
  writeWeights(p, w);
  const auto r = kt_common::runProcess(kInfo + " " + p, "");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* part :
       {"format version   2", "kind             ffnn", "input_dim 3, hidden 8, hidden_layers 2, output_dim 4",
        "parameters       140 (and 14 normalisation values)", "as the configuration expects", "matches the content",
        "metadata         2 entries", "created_by  kt_train --config ffnn", "youngs_modulus: 84000",
        "differs from the library's default limb in 1 parameter(s)",
        "material/youngs_modulus: 70000 (default) vs 84000 (this model), +20 %"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

TEST_F(WeightsInfo, ReportsAVersion1FileWithoutALimb) {
  const auto r = kt_common::runProcess(kInfo + " " + KT_INVERSE_TEST_DATA_DIR "/weights_v1_ffnn_tiny.ktw", "");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* part : {"format version   1", "metadata         0 entries (format version 1 has none)",
                           "limb             not recorded: kt_inverse_node cannot check"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

TEST_F(WeightsInfo, RefusesBrokenFilesAndBadArguments) {
  const std::string p = kDir + "/broken.ktw";
  writeWeights(p, randomFfnn());
  std::string b = slurp(p);
  b[b.size() / 2] ^= 0x01;
  std::ofstream(p, std::ios::binary | std::ios::trunc) << b;
  auto r = kt_common::runProcess(kInfo + " " + p, "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("CRC-32 mismatch"), std::string::npos) << r.err;
  r = kt_common::runProcess(kInfo, "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("expected one weights file, got 0"), std::string::npos) << r.err;
  r = kt_common::runProcess(kInfo + " --set-limb " + stiffLimbFile() + " " + p, "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--set-limb needs --out OUT"), std::string::npos) << r.err;
  // A limb recorded that does not parse: reported, exit status 1.
  WeightsFile w = randomFfnn();
  w.metadata = {{kLimbMetadataKey, "material:\n  youngs_modulus: soft\n"}};
  writeWeights(p, w);
  r = kt_common::runProcess(kInfo + " " + p, "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("limb             cannot be read"), std::string::npos) << r.out;
}

TEST_F(WeightsInfo, SetLimbKeepsTheTensorsAndReplacesTheLimb) {
  const std::string in = kDir + "/in.ktw", out = kDir + "/out.ktw", limb = stiffLimbFile();
  WeightsFile w = randomFfnn();
  w.metadata = {{kLimbMetadataKey, kt_cosserat_sim::toLimbYaml(kt_cosserat_sim::LimbFile{})}, {"dataset", "d.h5"}};
  writeWeights(in, w);
  auto r = kt_common::runProcess(kInfo + " --set-limb " + limb + " " + in + " --out " + out, "");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("replaces the limb"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("material/youngs_modulus: 70000 (recorded) vs 84000"), std::string::npos) << r.out;
  const WeightsFile stamped = readWeights(out);
  ASSERT_EQ(stamped.tensors.size(), w.tensors.size());
  for (std::size_t i = 0; i < w.tensors.size(); ++i) EXPECT_EQ(stamped.tensors[i].data, w.tensors[i].data);
  EXPECT_EQ(stamped.metadata.at("dataset"), "d.h5");
  EXPECT_EQ(stamped.metadata.at("limb_source"), "kt_weights_info --set-limb " + limb);
  const auto parsed = kt_cosserat_sim::parseLimbYaml(stamped.metadata.at(kLimbMetadataKey), out);
  EXPECT_EQ(parsed.model.material.youngs_modulus, 84000.0);

  // An existing output only with --force; never an input, never a device.
  const std::string before = slurp(out);
  r = kt_common::runProcess(kInfo + " --set-limb " + limb + " " + in + " --out " + out, "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("exists (use --force to replace it)"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out), before);
  EXPECT_EQ(kt_common::runProcess(kInfo + " --set-limb " + limb + " " + in + " --out " + out + " --force", "").status, 0);
  for (const std::string& target : {in, limb}) {
    r = kt_common::runProcess(kInfo + " --set-limb " + limb + " " + in + " --out " + target + " --force", "");
    EXPECT_EQ(r.status, 1) << target;
    EXPECT_NE(r.err.find("is the input"), std::string::npos) << r.err;
  }
  r = kt_common::runProcess(kInfo + " --set-limb " + limb + " " + in + " --out /dev/null --force", "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("/dev/null is a character device"), std::string::npos) << r.err;
  // A limb file that cannot be read: named, nothing written.
  std::ofstream(kDir + "/typo.yaml") << "material:\n  youngs_modulous: 1.0e+5\n";
  r = kt_common::runProcess(kInfo + " --set-limb " + kDir + "/typo.yaml " + in + " --out " + kDir + "/typo.ktw", "");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("typo.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(kDir + "/typo.ktw").good());
}

// The shipped models were stamped from version 1 files (models/README.md): each records limb.yaml's limb (the
// library's defaults, on which its dataset was generated), and its tensors and configuration are those of the
// version 1 file, byte for byte: the version 1 encoding rebuilt from it has the original's size and CRC-32.
TEST(ShippedModels, RecordTheDefaultLimbAndTheOriginalTensors) {
  struct Original {
    ModelKind kind;
    std::size_t size;
    uint32_t crc;
  };
  const Original originals[] = {{ModelKind::kGptStream, 9533230, 0x389172c4u},
                                {ModelKind::kGptWindow, 9546053, 0x5d53e086u},
                                {ModelKind::kFfnn, 271724, 0x8574b712u}};
  const std::string limb_yaml = kt_cosserat_sim::toLimbYaml(kt_cosserat_sim::readLimbFile(KT_LIMB_YAML));
  for (const Original& original : originals) {
    const std::string path = shippedModelPath(original.kind);
    WeightsFile w = readWeights(path);
    EXPECT_EQ(w.version, 2u) << path;
    ASSERT_TRUE(w.metadata.count(kLimbMetadataKey)) << path;
    // Compared in canonical form: the stamp predates the limb file's tendon_friction key, whose default (0) it means.
    EXPECT_EQ(kt_cosserat_sim::toLimbYaml(kt_cosserat_sim::parseLimbYaml(w.metadata.at(kLimbMetadataKey), path)),
              limb_yaml)
        << path;
    EXPECT_TRUE(
        kt_cosserat_sim::compareLimbModels(kt_cosserat_sim::LimbModel{},
                                           kt_cosserat_sim::parseLimbYaml(w.metadata.at(kLimbMetadataKey), path).model)
            .empty())
        << path;
    w.metadata.clear();
    std::string v1 = encodeWeights(w, path);
    v1[8] = 1;                 // version 1 ...
    v1.resize(v1.size() - 8);  // ... has no metadata section (its empty count) before the CRC
    EXPECT_EQ(v1.size() + 4, original.size) << path;
    EXPECT_EQ(crc32Update(0, v1.data(), v1.size()), original.crc) << path;
  }
}

}  // namespace
