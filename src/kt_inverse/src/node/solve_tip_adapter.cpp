#include "solve_tip_adapter.hpp"

#include "kt_inverse/weights_file.hpp"

#include <utility>

namespace kt_inverse {
namespace inverse_node {

static_assert(static_cast<int>(TipStatus::kReached) == kt_msgs::SolveTip::Response::REACHED &&
                  static_cast<int>(TipStatus::kUnreachable) == kt_msgs::SolveTip::Response::UNREACHABLE &&
                  static_cast<int>(TipStatus::kFailed) == kt_msgs::SolveTip::Response::FAILED &&
                  static_cast<int>(TipStatus::kRejected) == kt_msgs::SolveTip::Response::REJECTED,
              "TipStatus must keep kt_msgs/SolveTip's codes");

std::unique_ptr<TipSolver> makeTipSolver(const InverseNodeParameters& p) {
  const std::string path = p.modelPath();
  std::unique_ptr<TensionPredictor> guess = makePredictor(readWeights(path), path, p.variant);
  return std::make_unique<TipSolver>(std::move(guess), p.ikModel(), p.solver, p.refiner, p.maneuverOptions());
}

TipQuery tipQuery(const kt_msgs::SolveTip::Request& request, const Eigen::Vector3d& target,
                  const RefinerOptions& node_refiner) {
  TipQuery query;
  query.target = target;
  query.redundancy = request.redundancy.empty() ? redundancyName(node_refiner) : request.redundancy;
  if (request.use_seed) {
    query.seed = Eigen::Vector4d(request.seed_tension[0], request.seed_tension[1], request.seed_tension[2],
                                 request.seed_tension[3]);
  }
  query.timeout = request.timeout;
  return query;
}

kt_msgs::SolveTip::Response tipResponse(const TipAnswer& answer) {
  kt_msgs::SolveTip::Response response;
  response.status = static_cast<std::uint8_t>(answer.status);
  response.message = answer.message;
  for (int i = 0; i < 4; ++i) response.tension[i] = answer.tension(i);
  response.model_tip.x = answer.model_tip.x();
  response.model_tip.y = answer.model_tip.y();
  response.model_tip.z = answer.model_tip.z();
  response.nearest_distance = answer.nearest_distance;
  response.reachable = answer.reachable;
  response.commands = static_cast<std::int32_t>(answer.plan.size());
  for (const Eigen::Vector4d& command : answer.plan)
    response.plan.insert(response.plan.end(), command.data(), command.data() + 4);
  return response;
}

kt_msgs::SolveTip::Response rejectedTipResponse(const std::string& why) {
  TipAnswer answer;
  answer.status = TipStatus::kRejected;
  answer.message = why;
  return tipResponse(answer);
}

}  // namespace inverse_node
}  // namespace kt_inverse
