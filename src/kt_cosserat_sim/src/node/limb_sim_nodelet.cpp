// kt_cosserat_sim/LimbSimNodelet: limb_sim_node as a nodelet (limb_sim_node.hpp), so that commands and limb states
// pass between nodelets of one manager as shared pointers, without serialization or a TCP hop
// (kt_bringup/launch/bringup_nodelet.launch). Parameters as the executable's: the nodelet's private namespace.
#include "limb_sim_node.hpp"

#include <nodelet/exception.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <exception>
#include <memory>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

class LimbSimNodelet : public nodelet::Nodelet {
 private:
  // Refused parameters or URDF: FATAL as the executable logs it, then the exception tells the manager that this
  // nodelet did not start (it unloads it and `nodelet load` exits non-zero); the manager and its other nodelets run
  // on.
  void onInit() override {
    try {
      node_ = std::make_unique<LimbSimNode>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("limb_sim_node: %s", e.what());
      throw nodelet::Exception("limb_sim_node not started: " + std::string(e.what()));
    }
  }

  std::unique_ptr<LimbSimNode> node_;
};

}  // namespace limb_sim
}  // namespace kt_cosserat_sim

PLUGINLIB_EXPORT_CLASS(kt_cosserat_sim::limb_sim::LimbSimNodelet, nodelet::Nodelet)
