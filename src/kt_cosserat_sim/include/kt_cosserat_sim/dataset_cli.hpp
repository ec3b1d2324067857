// kt_dataset: command-line front end of the dataset generator (dataset.hpp) and its HDF5 writer.
//   kt_dataset [--episodes N] [--steps N] [--seed S] [--mode iid|walk|point_to_point|reversal|mixture]
//              [--step SIGMA | --step-range LO:HI] [--threads N] [--out FILE] [--force] [--quiet]
//              [model flags as kt_forward]
// Exit status: 0 written (also with non-converged steps, which are warned about and recorded with converged = 0),
// 1 usage error (an --out that output_file.hpp refuses included: checked before the generation) or a failure to
// write the file.
#pragma once

#include "kt_cosserat_sim/dataset.hpp"
#include "kt_common/output_file.hpp"

#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

struct DatasetOptions {
  DatasetConfig config;
  std::string out = "kt_dataset.h5";
  bool force = false;  // replace an existing --out
  bool quiet = false;
  bool help = false;

  kt_common::OutputTarget outputTarget() const { return {out, force, {}, false}; }
};

struct DatasetArgs {
  DatasetOptions options;
  std::string error;  // non-empty: usage error, exit status 1
};

DatasetArgs parseDatasetArgs(const std::vector<std::string>& args);
std::string datasetUsage(const std::string& program);

// "120/1000 episodes (12.0 %), 45.3 episodes/s, 9060 steps/s, elapsed 2.6 s, ETA 19 s"
std::string formatProgress(int done, int total, int steps_per_episode, double elapsed);

}  // namespace cli
}  // namespace kt_cosserat_sim
