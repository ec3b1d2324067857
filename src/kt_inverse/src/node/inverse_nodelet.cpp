// kt_inverse/InverseNodelet: kt_inverse_node as a nodelet (inverse_node.hpp), so that goals, limb states and commands
// pass between nodelets of one manager as shared pointers, without serialization or a TCP hop
// (kt_bringup/launch/bringup_nodelet.launch). Parameters as the executable's: the nodelet's private namespace.
#include "inverse_node.hpp"
#include "inverse_node_parameters.hpp"

#include <nodelet/exception.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <exception>
#include <memory>
#include <string>

namespace kt_inverse {
namespace inverse_node {

class InverseNodelet : public nodelet::Nodelet {
 private:
  // Refused parameters or model file: FATAL as the executable logs it, then the exception tells the manager that
  // this nodelet did not start (it unloads it and `nodelet load` exits non-zero); the manager and its other
  // nodelets run on.
  void onInit() override {
    try {
      const InverseNodeParameters params = loadFromROS(getPrivateNodeHandle());
      node_ = std::make_unique<InverseNode>(getNodeHandle(), getPrivateNodeHandle(), params);
    } catch (const std::exception& e) {
      NODELET_FATAL("kt_inverse_node: %s", e.what());
      throw nodelet::Exception("kt_inverse_node not started: " + std::string(e.what()));
    }
  }

  std::unique_ptr<InverseNode> node_;
};

}  // namespace inverse_node
}  // namespace kt_inverse

PLUGINLIB_EXPORT_CLASS(kt_inverse::inverse_node::InverseNodelet, nodelet::Nodelet)
