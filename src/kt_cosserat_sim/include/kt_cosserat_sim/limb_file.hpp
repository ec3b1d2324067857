// The limb description file: one YAML layout (kt_cosserat_sim/config/limb.yaml, documented field by field in
// kt_cosserat_sim/docs/limb_file.md) for the limb model and its solver. Every tool reads it (--limb FILE), the nodes
// load it as parameters (limb_sim_node's ~, kt_inverse_node's ~model/), kt_calibrate writes it, kt_dataset stores
// it in the HDF5 file and kt_train in the weights file's metadata. ROS-free (yaml-cpp).
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_cosserat_sim {

struct LimbFile {
  LimbModel model;
  SolverOptions solver;
  SolverKind solver_kind = SolverKind::kTwoStage;
};

class LimbFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The first problem of a limb: validate() of the model and of the solver options, then the combination (the
// shooting solver implements the inextensible law only). Nothing when it is usable.
std::optional<std::string> validate(const LimbFile& limb);

// Parses the text of a limb file. Absent keys keep the library's defaults (the specification); an unknown key (a
// typo), a value of the wrong type or list length, an unknown axial law or solver method, a section or key written
// twice, malformed YAML, a text over 64 KiB or 1000 YAML nodes (yaml-cpp's memory) or a set that fails validate()
// throws LimbFileError "<source>: <key>: <problem>" (with the line where yaml-cpp gives one).
LimbFile parseLimbYaml(const std::string& text, const std::string& source);

// Reads and parses `path`: only a regular file of at most 64 KiB (a device, FIFO or directory is refused without
// blocking). Throws LimbFileError naming the path.
LimbFile readLimbFile(const std::string& path);

// The whole layout as YAML with exact decimals (the shortest that reads back to the same double):
// parseLimbYaml(toLimbYaml(x)) reproduces x bit for bit.
std::string toLimbYaml(const LimbFile& limb);

// The shortest decimal that reads back to `value`, spelled so that YAML 1.1 (PyYAML, rosparam) reads a float: with
// a dot and a signed exponent ("70000.0", "1.0e-09"); .inf, -.inf and .nan for the non-finite values.
std::string yamlNumber(double value);

// One model parameter that differs between two limbs: its key in the file ("material/youngs_modulus",
// "geometry/tendon_angles[2]", "axial_law" with 0/1 for inextensible/extensible) and both values (SI units).
struct LimbParameterDifference {
  std::string key;
  double a = 0.0;
  double b = 0.0;
  double relative() const;  // |a - b| / max(|a|, |b|), 0 when both are 0
  // Both values and the signed change from a to b, without the key: "70000 (a) vs 87500 (b), +25 %".
  std::string describe(const std::string& a_name, const std::string& b_name) const;
};

// Every LimbModel parameter (not the solver options) whose values differ by more than relative_tolerance.
std::vector<LimbParameterDifference> compareLimbModels(const LimbModel& a, const LimbModel& b,
                                                       double relative_tolerance = 1e-9);

// Human-readable, one difference a line: "material/youngs_modulus: 70000 (a) vs 87500 (b), +25 %".
std::string describeDifferences(const std::vector<LimbParameterDifference>& differences, const std::string& a_name,
                                const std::string& b_name);

}  // namespace kt_cosserat_sim
