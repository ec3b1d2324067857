// Fuzzes the weights loader: readWeights on each input as a file, and again with the input's last four bytes
// replaced by the CRC-32 of the bytes before them, so that mutations reach the configuration and tensor checks
// behind the CRC (a 300-byte file with a valid CRC made the old loader allocate gigabytes) and the metadata section
// of version 2 (corpus: *_v2*.ktw). An accepted file is turned into its predictor, which must predict finite
// tensions or refuse with an error.

#include <stdexcept>
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/weights_file.hpp"

namespace {

const std::string& scratchPath() {
  static const std::string path = kt_common::fuzz::scratchPath("weights.ktw");
  return path;
}

// Loads `bytes` as a weights file; true when accepted. Errors the loader and the runtimes document
// (std::runtime_error for the file, std::invalid_argument for a prediction they refuse) are a rejection.
bool load(const std::string& bytes) {
  kt_common::fuzz::writeScratchFile(scratchPath(), bytes);
  std::unique_ptr<kt_inverse::TensionPredictor> predictor;
  try {
    predictor = kt_inverse::makePredictor(kt_inverse::readWeights(scratchPath()), "fuzz");
  } catch (const std::runtime_error&) {
    return false;
  }
  Eigen::Vector3d tip(0.6, 0.0, 0.0);
  Eigen::Vector4d tensions = Eigen::Vector4d::Zero();
  for (int step = 0; step < 3; ++step) {
    const Eigen::Vector3d goal(0.55, 0.02 * step, -0.01);
    try {
      tensions = predictor->predict(tip, tensions, goal);
    } catch (const std::invalid_argument&) {
      return true;  // refused (e.g. the weights give a non-finite output): the history stays as it was
    } catch (const std::runtime_error&) {
      return true;
    }
    if (!tensions.allFinite())
      throw kt_common::fuzz::Finding("predict() returned non-finite tensions without an error");
    tip = goal;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "weights_file";
  target.dictionary = {"KTWEIGHT",       "tok_emb.weight", "pos_emb", "blocks.0.",
                       "norm.input_std", "fc.0.weight",    "limb",    "created_by"};
  target.run = [](const std::string& input) {
    bool accepted = load(input);
    if (input.size() >= 4) {
      std::string fixed = input;
      const uint32_t crc = kt_inverse::crc32Update(0, fixed.data(), fixed.size() - 4);
      for (int b = 0; b < 4; ++b) fixed[fixed.size() - 4 + b] = static_cast<char>((crc >> (8 * b)) & 0xff);
      if (fixed != input) accepted = load(fixed) || accepted;
    }
    return accepted;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
