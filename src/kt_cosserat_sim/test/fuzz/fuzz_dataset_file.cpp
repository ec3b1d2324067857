// Fuzzes the dataset reader (readDatasetHdf5: kt_train's and kt_evaluate's --data) on each input written to a file;
// the seed is a small file of kt_dataset. Each input is refused with std::runtime_error or read; a read dataset has
// the arrays of its extent, /mode codes in range and a limb that parses (the reader checks it).

#include <stdexcept>
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/dataset_hdf5.hpp"

namespace {

const std::string& scratchPath() {
  static const std::string path = kt_common::fuzz::scratchPath("dataset.h5");
  return path;
}

bool readInput(const std::string& input) {
  kt_common::fuzz::writeScratchFile(scratchPath(), input);
  kt_cosserat_sim::cli::Dataset dataset;
  try {
    dataset = kt_cosserat_sim::cli::readDatasetHdf5(scratchPath());
  } catch (const std::runtime_error&) {
    return false;
  }
  const auto steps = static_cast<std::size_t>(dataset.episodes) * static_cast<std::size_t>(dataset.steps);
  if (dataset.tensions.size() != 4 * steps || dataset.tip_position.size() != 3 * steps ||
      dataset.converged.size() != steps || dataset.iterations.size() != steps || dataset.residual.size() != steps ||
      dataset.split.size() != static_cast<std::size_t>(dataset.episodes) ||
      dataset.mode.size() != static_cast<std::size_t>(dataset.episodes)) {
    throw kt_common::fuzz::Finding("a dataset read with arrays of another size than its extent");
  }
  for (std::uint8_t code : dataset.mode) {
    if (code >= kt_cosserat_sim::cli::kEpisodeModeCount)
      throw kt_common::fuzz::Finding("a /mode code out of range read");
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "dataset_file";
  target.dictionary = {"HEAP", "TREE", "SNOD", "GCOL", "tensions", "limb_yaml", "rest_tip", "mode", "units"};
  target.run = readInput;
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
