// HDF5 file of a generated dataset (libhdf5's C++ API). Layout, documented for h5py/pandas users in
// docs/dataset_format.md:
//   /tensions      float64 [episodes, steps, 4]  N, T1..T4 of each step (step 0 = rest, all zero)
//   /tip_position  float64 [episodes, steps, 3]  m, tip x y z in limb_base (NaN where the solver gave no shape)
//   /converged     uint8   [episodes, steps]     1 converged, 0 not
//   /iterations    int32   [episodes, steps]     solver iterations
//   /residual      float64 [episodes, steps]     N m, the solver's equilibrium residual
//   /split         uint8   [episodes]            0 train, 1 test
//   /mode          uint8   [episodes]            the episode's protocol: 0 iid, 1 walk, 2 point_to_point, 3 reversal
//   /rest_tip      float64 [3]                   m, the tip at zero tensions
//   /limb_yaml     string (fixed length, UTF-8)  the limb of the data, a limb file
// Every dataset has the string attributes "units" and "description"; the root group carries the generation
// settings and the model parameters as attributes for h5py users (see encodeDatasetHdf5), which the reader ignores.
#pragma once

#include "kt_cosserat_sim/dataset.hpp"
#include "kt_common/output_file.hpp"

#include <string>

namespace kt_cosserat_sim {
namespace cli {

// 2: the root attribute limb_yaml (the limb file of the data). 3: /mode and the trajectory attributes (mode_codes,
// walk_step_min ... reversal_peak_min, instead of walk_step). 4: the reader's inputs are all datasets: /limb_yaml (a
// fixed-length string) and /rest_tip replace the root attributes of those names. The reader reads no attribute:
// libhdf5 1.10 decodes attribute messages and variable-length strings without bounds checks, and a damaged file
// crashed or hung it there. Files of format 3 or older are refused (no /limb_yaml).
constexpr int kDatasetFormatVersion = 4;

// The reader's bound of /limb_yaml, about 2 KiB (the weights file's metadata takes up to 64 KiB).
constexpr std::size_t kMaxLimbYamlBytes = 64 * 1024;

// The HDF5 file as bytes, built in memory. Throws std::runtime_error on failure.
std::string encodeDatasetHdf5(const Dataset& dataset, const DatasetConfig& config);

// Writes the file with writeOutputBytes (refused targets, temporary file renamed on success; output_file.hpp).
// Throws std::runtime_error on failure.
void writeDatasetHdf5(const kt_common::OutputTarget& target, const Dataset& dataset, const DatasetConfig& config);

// Reads the arrays, /rest_tip and /limb_yaml back (not the failure messages); throws std::runtime_error on
// failure: not a regular file, a file of format 3 or older, a /mode code above 3, a /limb_yaml that is not a limb
// file, and any dataset whose type, extent or storage is not what encodeDatasetHdf5 writes (each checked before
// libhdf5 copies it, so that a damaged or crafted file is an error, not a crash or an allocation beyond the file's
// size).
Dataset readDatasetHdf5(const std::string& path);

}  // namespace cli
}  // namespace kt_cosserat_sim
