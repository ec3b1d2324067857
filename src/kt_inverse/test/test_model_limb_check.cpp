// checkModelLimb: the model file's limb (weights metadata "limb") against kt_inverse_node's IK model: the same limb,
// another one (every differing parameter named with both values and the change), none recorded, an unreadable one.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "kt_inverse/weights_file.hpp"
#include "model_limb_check.hpp"

using kt_inverse::inverse_node::checkModelLimb;
using kt_inverse::inverse_node::ModelLimbCheck;

namespace {

std::map<std::string, std::string> metadataOf(const kt_cosserat_sim::LimbModel& model) {
  kt_cosserat_sim::LimbFile limb;
  limb.model = model;
  return {{kt_inverse::kLimbMetadataKey, kt_cosserat_sim::toLimbYaml(limb)}, {"created_by", "test"}};
}

}  // namespace

TEST(ModelLimbCheck, TheSameLimbPasses) {
  const ModelLimbCheck c = checkModelLimb(metadataOf({}), kt_cosserat_sim::LimbModel{}, "m.ktw");
  EXPECT_EQ(c.result, ModelLimbCheck::Result::kSame);
  EXPECT_TRUE(c.differences.empty());
  EXPECT_EQ(c.message, "model m.ktw was trained for the IK model's limb (~model/)");
}

TEST(ModelLimbCheck, EveryDifferingParameterIsNamedWithBothValues) {
  kt_cosserat_sim::LimbModel ik;  // a stiffer limb with thicker tendon routing at the base
  ik.material.youngs_modulus = 84000.0;
  ik.geometry.tendon_offset_base = 0.022;
  const ModelLimbCheck c = checkModelLimb(metadataOf({}), ik, "m.ktw");
  EXPECT_EQ(c.result, ModelLimbCheck::Result::kDifferent);
  ASSERT_EQ(c.differences.size(), 2u);
  EXPECT_NE(c.message.find("model m.ktw was trained for another limb than the IK model's (~model/): 2 parameter(s) "
                           "differ:\n  "),
            std::string::npos)
      << c.message;
  EXPECT_NE(c.message.find("\n  material/youngs_modulus: 70000 (model) vs 84000 (IK model), +20 %"), std::string::npos)
      << c.message;
  EXPECT_NE(c.message.find("\n  geometry/tendon_offset_base: 0.02 (model) vs 0.022 (IK model), +10 %"),
            std::string::npos)
      << c.message;
  EXPECT_NE(c.message.back(), '\n');
}

TEST(ModelLimbCheck, AModelWithoutALimbCannotBeChecked) {
  const ModelLimbCheck c = checkModelLimb({{"created_by", "kt_train"}}, kt_cosserat_sim::LimbModel{}, "old.ktw");
  EXPECT_EQ(c.result, ModelLimbCheck::Result::kUnknown);
  EXPECT_NE(c.message.find("model old.ktw records no limb"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("cannot check"), std::string::npos) << c.message;
}

TEST(ModelLimbCheck, AnUnreadableLimbCannotBeChecked) {
  const ModelLimbCheck c =
      checkModelLimb({{kt_inverse::kLimbMetadataKey, "material: [unclosed"}}, kt_cosserat_sim::LimbModel{}, "bad.ktw");
  EXPECT_EQ(c.result, ModelLimbCheck::Result::kUnknown);
  EXPECT_NE(c.message.find("cannot be read"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("bad.ktw (metadata limb)"), std::string::npos) << c.message;
}
