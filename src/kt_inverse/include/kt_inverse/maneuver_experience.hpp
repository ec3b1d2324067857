// A ManeuverPlanner's experience, the approach maneuvers it has solved, as a file: saved by one run (kt_ik
// --save-experience) and given to a planner of a later run (ManeuverPlanner::learn, kt_ik --experience), so that the
// later run starts as fast as the earlier one ended (docs/exact_ik.md, "Approach maneuvers"). The maneuvers are those
// of one limb: the tip g(P, F) of [0, P, F] depends on the limb model alone, not on a goal or a history. ROS-free.
//
// File: CSV (kt_common/csv_reader.hpp) with '#' comment lines and a required header row, one maneuver per row, 35
// numbers in the planner's coordinates x = (F, O), O = P - F the overshoot:
//   F1..F4, O1..O4   N, the release F and the overshoot O (P = F + O the pull)
//   x, y, z          m, limb_base: the tip the maneuver left
//   dx_dF1 .. dz_dO4 m/N, the Jacobian dg/d(F, O) the planner ended with, row by row (x: F1..F4, O1..O4; y; z)
// written with 17 significant digits, so that a saved and reloaded experience gives the planner bit for bit the
// answers it gives the experience it was saved from.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_inverse {

/// One solved maneuver [0, P, F]: where the planner's Gauss-Newton ended on a goal it reached, a start for later goals.
struct SolvedManeuver {
  Eigen::Vector4d release = Eigen::Vector4d::Zero();                           ///< F (N)
  Eigen::Vector4d overshoot = Eigen::Vector4d::Zero();                         ///< O = P - F >= 0 (N)
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();                               ///< g(P, F) (m, limb_base)
  Eigen::Matrix<double, 3, 8> jacobian = Eigen::Matrix<double, 3, 8>::Zero();  ///< dg/d(F, O) (m/N)

  Eigen::Vector4d pull() const { return release + overshoot; }
};

/// The most maneuvers a file may hold (a crafted file cannot make a reader hold more).
constexpr std::size_t kMaxExperienceManeuvers = 65536;

/// A file the reader refuses: "<source>:<line>: <problem>" or "<source>: <problem>".
class ExperienceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file's text for `maneuvers`, in their order.
std::string formatExperience(const std::vector<SolvedManeuver>& maneuvers);

/// The maneuvers of a file's text, in its order; `source` names it in messages. Throws ExperienceError for a missing
/// or wrong header row, a row that is not 35 finite numbers, a negative release or overshoot, more than
/// kMaxExperienceManeuvers rows, or a line the CSV reader refuses (too long, too many). The tensions' upper bound
/// and the tips are the limb's, checked by ManeuverPlanner::learn.
std::vector<SolvedManeuver> parseExperience(std::istream& in, const std::string& source);

/// parseExperience of a file; ExperienceError also when it cannot be opened or read, or is not a regular file.
std::vector<SolvedManeuver> readExperienceFile(const std::string& path);

}  // namespace kt_inverse
