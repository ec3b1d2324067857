// The limb of the maneuver planner's tests: the library's default limb (in water) with tendon friction mu, solved
// with the default solver options. No ROS.
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

namespace kt_inverse {
namespace test {

inline const kt_cosserat_sim::SolverOptions kSolver{};

inline kt_cosserat_sim::LimbModel withFriction(double mu) {
  kt_cosserat_sim::LimbModel model;
  model.tendon_friction = mu;
  return model;
}

}  // namespace test
}  // namespace kt_inverse
