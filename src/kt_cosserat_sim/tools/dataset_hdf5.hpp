// HDF5 file of a generated dataset (libhdf5's C++ API). Layout, documented for h5py/pandas users in
// docs/dataset_format.md:
//   /tensions      float64 [episodes, steps, 4]  N, T1..T4 of each step (step 0 = rest, all zero)
//   /tip_position  float64 [episodes, steps, 3]  m, tip x y z in limb_base (NaN where the solver gave no shape)
//   /converged     uint8   [episodes, steps]     1 converged, 0 not
//   /iterations    int32   [episodes, steps]     solver iterations
//   /residual      float64 [episodes, steps]     N m, the solver's equilibrium residual
//   /split         uint8   [episodes]            0 train, 1 test
//   /mode          uint8   [episodes]            the episode's protocol: 0 iid, 1 walk, 2 point_to_point, 3 reversal
// Every dataset has the string attributes "units" and "description"; the root group carries the generation
// settings and the model parameters as attributes (see writeDatasetHdf5).
#pragma once

#include "dataset.hpp"
#include "output_file.hpp"

#include <string>

namespace kt_cosserat_sim {
namespace cli {

// 2: the root attribute limb_yaml (the limb file of the data); version 1 files have none and still load.
// 3: /mode and the trajectory attributes (mode_codes, walk_step_min ... reversal_peak_min, instead of walk_step);
// files without /mode load with every episode of the root attribute's mode ("walk", else iid).
constexpr int kDatasetFormatVersion = 3;

// The HDF5 file as bytes, built in memory. Throws std::runtime_error on failure.
std::string encodeDatasetHdf5(const Dataset& dataset, const DatasetConfig& config);

// Writes the file with writeOutputBytes (refused targets, temporary file renamed on success; output_file.hpp).
// Throws std::runtime_error on failure.
void writeDatasetHdf5(const OutputTarget& target, const Dataset& dataset, const DatasetConfig& config);

// Reads the arrays and the limb_yaml attribute back (not the failure messages); throws std::runtime_error on
// failure, a /mode code above 3 included.
Dataset readDatasetHdf5(const std::string& path);

}  // namespace cli
}  // namespace kt_cosserat_sim
