// kt/solve_tip's ROS side without a master: the TipSolver of the node's parameters (the IK model, refiner and
// maneuver options and tension box of makeInverseModel, its own learned model from the same file) and the
// conversions between kt_msgs/SolveTip and the ROS-free query (solve_tip_service.hpp).
#pragma once

#include "inverse_node_parameters.hpp"
#include "solve_tip_service.hpp"

#include <kt_msgs/SolveTip.h>

#include <memory>

namespace kt_inverse {
namespace inverse_node {

/// Throws what readWeights, makePredictor and the planner throw.
std::unique_ptr<TipSolver> makeTipSolver(const InverseNodeParameters& parameters);

/// The query of a request whose target the node has transformed into its base frame (`target`, m); an empty
/// redundancy is the node's current one (`node_refiner`: live parameters change it).
TipQuery tipQuery(const kt_msgs::SolveTip::Request& request, const Eigen::Vector3d& target,
                  const RefinerOptions& node_refiner);

/// The response of an answer.
kt_msgs::SolveTip::Response tipResponse(const TipAnswer& answer);

/// A REJECTED response with the reason (a target the goal policy refuses).
kt_msgs::SolveTip::Response rejectedTipResponse(const std::string& why);

}  // namespace inverse_node
}  // namespace kt_inverse
