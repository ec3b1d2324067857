// rostest node (limb_yaml_parameter.test): the limb as one parameter holding a limb file's text (limb_yaml, which
// the launch files set with <param type="str" textfile="..."/>). The nodes read it with the tools' reader: a file
// with a section written twice stops the node as it stops kt_forward (rosparam's load of that file kept the last
// section, and the node and kt_forward disagreed), a good file is the tools' limb bit for bit, and the limb
// given both as limb_yaml and as parameters is refused. No node runs: the loader is called on namespaces set here.
#include "kt_cosserat_sim/limb_sim_parameters.hpp"

#include "kt_cosserat_sim/limb_file.hpp"

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <string>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::limb_sim;

namespace {

const std::string kTwice =
    "geometry:\n  length: 0.6\nmaterial:\n  youngs_modulus: 87500.0\ngeometry:\n  tendon_offset_tip: 0.003\n";
const std::string kStiffer =
    "geometry:\n  tendon_offset_tip: 0.003\nmaterial:\n  youngs_modulus: 87500.0\nsolver:\n  nodes: 31\n";

// The ParameterError of loading limb_sim_node's parameters from `ns`; empty when they load.
std::string loadError(const std::string& ns) {
  try {
    loadFromROS(ros::NodeHandle(ns));
  } catch (const ParameterError& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(LimbYamlParameter, ASectionWrittenTwiceStopsTheNode) {
  ros::NodeHandle("/twice").setParam("limb_yaml", kTwice);
  const std::string error = loadError("/twice");
  EXPECT_TRUE(contains(error,
                       "limb file /twice/limb_yaml: geometry: duplicate section (write its keys in one "
                       "geometry:) (line 5)"))
      << error;
}

TEST(LimbYamlParameter, TheNodesLimbIsTheToolsLimb) {
  ros::NodeHandle("/stiffer").setParam("limb_yaml", kStiffer);
  const LimbSimParameters p = loadFromROS(ros::NodeHandle("/stiffer"));
  const LimbFile tools = parseLimbYaml(kStiffer, "stiffer.yaml");
  EXPECT_TRUE(compareLimbModels(p.model, tools.model, 0.0).empty())
      << describeDifferences(compareLimbModels(p.model, tools.model, 0.0), "node", "tools");
  EXPECT_EQ(p.model.material.youngs_modulus, 87500.0);
  EXPECT_EQ(p.solver.nodes, 31);
  EXPECT_EQ(toLimbYaml(LimbFile{p.model, p.solver, p.solver_kind}), toLimbYaml(tools));
}

TEST(LimbYamlParameter, EveryRefusalOfTheFileReaderStopsTheNode) {
  std::string flow = "{";
  while (flow.size() < (60u << 10) - 2) flow += "0,";
  flow.back() = '}';
  const std::pair<std::string, std::string> cases[] = {
      {"solver: {tolerance: 1.0e-300, max_iterations: 2147483647}\n", "tolerance = 1e-300 must be in"},
      {"material:\n  youngs_modulu: 1.0\n", "material/youngs_modulu: unknown key"},
      {"material:\n  youngs_modulus: 70e3\n", "is a string, not a number, in YAML 1.1"},
      {flow, "holds more than 1000 YAML nodes"},
      {"a: 1\n---\nb: 2\n", "more than one YAML document"},
  };
  for (const auto& [text, message] : cases) {
    ros::NodeHandle("/refused").setParam("limb_yaml", text);
    const std::string error = loadError("/refused");
    EXPECT_FALSE(error.empty()) << text;
    EXPECT_TRUE(contains(error, message)) << error;
  }
  ros::NodeHandle("/refused").setParam("limb_yaml", 3);
  EXPECT_TRUE(contains(loadError("/refused"), "/refused/limb_yaml must be a string")) << loadError("/refused");
  // After the refusals the same namespace with a good text loads.
  ros::NodeHandle("/refused").setParam("limb_yaml", kStiffer);
  EXPECT_EQ(loadError("/refused"), "");
}

TEST(LimbYamlParameter, TheLimbGivenBothWaysIsRefused) {
  ros::NodeHandle nh("/both");
  nh.setParam("limb_yaml", kStiffer);
  nh.setParam("geometry/length", 0.5);
  nh.setParam("max_tension", 8.0);
  const std::string error = loadError("/both");
  EXPECT_TRUE(contains(error,
                       "the limb is given twice: as the limb file /both/limb_yaml and as the parameters "
                       "/both/geometry/length, /both/max_tension"))
      << error;
}

TEST(LimbYamlParameter, WithoutItTheLimbKeysAreParametersAsBefore) {
  ros::NodeHandle nh("/keys");
  nh.setParam("geometry/length", 0.5);
  nh.setParam("solver/nodes", 31);
  const LimbSimParameters p = loadFromROS(nh);
  EXPECT_EQ(p.model.geometry.length, 0.5);
  EXPECT_EQ(p.solver.nodes, 31);
}

// kt_inverse_node reads its IK model under model/ with the same function.
TEST(LimbYamlParameter, UnderAPrefixAsKtInverseNodesModel) {
  ros::NodeHandle nh("/ik");
  nh.setParam("model/limb_yaml", kTwice);
  LimbModel model;
  SolverOptions solver;
  SolverKind kind = SolverKind::kTwoStage;
  ros_params::Reader r(nh);
  try {
    readLimbModel(r, nh, "model/", model, solver, kind);
    ADD_FAILURE() << "a section written twice was read";
  } catch (const ParameterError& e) {
    EXPECT_TRUE(contains(e.what(), "limb file /ik/model/limb_yaml: geometry: duplicate section")) << e.what();
  }
  nh.setParam("model/limb_yaml", kStiffer);
  ros_params::Reader again(nh);
  readLimbModel(again, nh, "model/", model, solver, kind);
  EXPECT_EQ(model.material.youngs_modulus, 87500.0);
  EXPECT_TRUE(again.unknownKeys().empty());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_limb_yaml_parameter");
  ros::NodeHandle nh;
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
