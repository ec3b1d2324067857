// Reading the mount, the nominal shape and the tendon joints from the limb's URDF with urdfdom, without a master.
#include "kt_cosserat_sim/limb_description.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

using namespace kt_cosserat_sim::limb_sim;
using kt_cosserat_sim::kTendonCount;

namespace {

std::string urdf(const std::string& mount_origin, const std::string& tip_origin, const std::string& tip_type = "fixed",
                 const std::string& mount_type = "fixed") {
  return "<?xml version=\"1.0\"?>\n<robot name=\"limb\">\n"
         "  <link name=\"world\"/>\n  <link name=\"limb_base\"/>\n  <link name=\"limb_tip\"/>\n"
         "  <joint name=\"mount\" type=\"" +
         mount_type +
         "\">\n    <parent link=\"world\"/>\n"
         "    <child link=\"limb_base\"/>\n    " +
         mount_origin + "\n" +
         (mount_type == "revolute"
              ? "    <axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n"
              : "") +
         "  </joint>\n"
         "  <joint name=\"nominal_shape\" type=\"" +
         tip_type +
         "\">\n    <parent link=\"limb_base\"/>\n"
         "    <child link=\"limb_tip\"/>\n    " +
         tip_origin + "\n  </joint>\n</robot>\n";
}

const std::string kHanging = "<origin xyz=\"0 0 1.2\" rpy=\"0 1.5707963267948966 0\"/>";
const std::string kStraight = "<origin xyz=\"0.6 0 0\" rpy=\"0 0 0\"/>";

std::string errorOf(const std::string& xml, double length = 0.6) {
  try {
    checkNominalShape(parseLimbDescription(xml, "world", "limb_base", "limb_tip"), length);
  } catch (const DescriptionError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LimbDescription, MountAndNominalShape) {
  const LimbDescription d = parseLimbDescription(urdf(kHanging, kStraight), "world", "limb_base", "limb_tip");
  EXPECT_EQ(d.robot_name, "limb");
  EXPECT_TRUE(d.world_T_base.translation().isApprox(Eigen::Vector3d(0, 0, 1.2)));
  // Hanging: +x of limb_base points down (-z of world).
  EXPECT_TRUE((d.world_T_base.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(d.nominalLength(), 0.6, 1e-15);
  EXPECT_NO_THROW(checkNominalShape(d, 0.6));
}

TEST(LimbDescription, FloatingTipJointAndIntermediateMountLinks) {
  const std::string xml =
      "<robot name=\"rig\"><link name=\"world\"/><link name=\"tank\"/><link name=\"limb_base\"/>"
      "<link name=\"limb_tip\"/>"
      "<joint name=\"tank_joint\" type=\"fixed\"><parent link=\"world\"/><child link=\"tank\"/>"
      "<origin xyz=\"1 2 0\"/></joint>"
      "<joint name=\"mount\" type=\"fixed\"><parent link=\"tank\"/><child link=\"limb_base\"/>"
      "<origin xyz=\"0 0 0.5\"/></joint>"
      "<joint name=\"tip\" type=\"floating\"><parent link=\"limb_base\"/><child link=\"limb_tip\"/>"
      "<origin xyz=\"0.6 0 0\"/></joint></robot>";
  const LimbDescription d = parseLimbDescription(xml, "world", "limb_base", "limb_tip");
  EXPECT_TRUE(d.world_T_base.translation().isApprox(Eigen::Vector3d(1, 2, 0.5)));
  EXPECT_NO_THROW(checkNominalShape(d, 0.6));
}

TEST(LimbDescription, LengthMismatchIsAClearError) {
  const std::string e = errorOf(urdf(kHanging, kStraight), 0.5);
  EXPECT_NE(e.find("nominal length 0.6 m"), std::string::npos) << e;
  EXPECT_NE(e.find("geometry/length = 0.5 m"), std::string::npos) << e;
}

TEST(LimbDescription, BentNominalShapeIsRejected) {
  const std::string e = errorOf(urdf(kHanging, "<origin xyz=\"0.6 0.1 0\"/>"));
  EXPECT_NE(e.find("straight along +x"), std::string::npos) << e;
  const std::string r = errorOf(urdf(kHanging, "<origin xyz=\"0.6 0 0\" rpy=\"0 0 0.3\"/>"));
  EXPECT_NE(r.find("straight along +x"), std::string::npos) << r;
}

TEST(LimbDescription, MalformedUrdfIsAClearError) {
  const std::string e = errorOf("<robot name=\"limb\"><link name=\"world\"></robot>");
  EXPECT_NE(e.find("not a valid URDF"), std::string::npos) << e;
  EXPECT_NE(errorOf("").find("empty"), std::string::npos);
  EXPECT_NE(errorOf("this is not xml").find("not a valid URDF"), std::string::npos);
}

TEST(LimbDescription, UnknownFrameIsAClearError) {
  try {
    parseLimbDescription(urdf(kHanging, kStraight), "world", "limb_base", "limb_end");
    FAIL() << "no error";
  } catch (const DescriptionError& e) {
    EXPECT_NE(std::string(e.what()).find("no link 'limb_end'"), std::string::npos) << e.what();
  }
}

TEST(LimbDescription, MovingMountIsRejected) {
  const std::string e = errorOf(urdf(kHanging, kStraight, "fixed", "revolute"));
  EXPECT_NE(e.find("joint 'mount'"), std::string::npos) << e;
  EXPECT_NE(e.find("must be fixed"), std::string::npos) << e;
}

TEST(LimbDescription, FramesInTheWrongOrderAreRejected) {
  try {
    parseLimbDescription(urdf(kHanging, kStraight), "world", "limb_tip", "limb_base");
    FAIL() << "no error";
  } catch (const DescriptionError& e) {
    EXPECT_NE(std::string(e.what()).find("is not below link 'limb_tip'"), std::string::npos) << e.what();
  }
}

namespace {

// The limb's URDF with prismatic joints `names` below limb_base at the origins `origins` ("x y z"), in that order.
std::string withTendons(const std::vector<std::string>& names, const std::vector<std::string>& origins) {
  std::string xml = urdf(kHanging, kStraight);
  std::string extra;
  for (std::size_t i = 0; i < names.size(); ++i) {
    extra += "<link name=\"" + names[i] + "_exit\"/><joint name=\"" + names[i] +
             "\" type=\"prismatic\"><parent link=\"limb_base\"/><child link=\"" + names[i] + "_exit\"/><origin xyz=\"" +
             origins[i] +
             "\"/><axis xyz=\"-1 0 0\"/><limit lower=\"-0.6\" upper=\"0.6\" effort=\"10\" velocity=\"1\"/></joint>";
  }
  return xml.insert(xml.rfind("</robot>"), extra);
}

const std::array<double, kTendonCount> kShippedAngles = {0.0, 0.5 * M_PI, M_PI, 1.5 * M_PI};
const std::vector<std::string> kOnAxes = {"0 0.02 0", "0 0 0.02", "0 -0.02 0", "0 0 -0.02"};

std::string tendonError(const std::string& xml, const std::array<double, kTendonCount>& angles = kShippedAngles) {
  try {
    parseTendonJoints(xml, "limb_base", angles);
  } catch (const DescriptionError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TendonJoints, OrderedByTheirAngleNotByNameOrDeclaration) {
  // Declared -z, -y, +z, +y: tendons 4, 3, 2, 1.
  const std::string xml =
      withTendons({"pull_a", "pull_b", "pull_c", "pull_d"}, {"0 0 -0.02", "0 -0.02 0", "0.001 0 0.02", "0 0.02 0"});
  const std::vector<TendonJoint> joints = parseTendonJoints(xml, "limb_base", kShippedAngles);
  ASSERT_EQ(joints.size(), 4u);
  const std::array<std::string, kTendonCount> names = tendonNames(joints);
  EXPECT_EQ(names, (std::array<std::string, kTendonCount>{"pull_d", "pull_c", "pull_b", "pull_a"}));
  EXPECT_EQ(joints[1].link, "pull_c_exit");
  EXPECT_TRUE(joints[1].base_T_link.translation().isApprox(Eigen::Vector3d(0.001, 0, 0.02)));
  // The whole description still parses as before.
  const LimbDescription d = parseLimbDescription(xml, "world", "limb_base", "limb_tip");
  EXPECT_NO_THROW(checkNominalShape(d, 0.6));
}

TEST(TendonJoints, FollowTheLimbsTendonAngles) {
  const std::string xml =
      withTendons({"t1", "t2", "t3", "t4"}, {"0 0.01 0.01", "0 -0.01 0.01", "0 -0.01 -0.01", "0 0.01 -0.01"});
  const std::array<double, kTendonCount> rotated = {0.25 * M_PI, 0.75 * M_PI, 1.25 * M_PI, 1.75 * M_PI};
  EXPECT_EQ(tendonNames(parseTendonJoints(xml, "limb_base", rotated)),
            (std::array<std::string, kTendonCount>{"t1", "t2", "t3", "t4"}));
  // The same joints against the shipped angles: no tendon is there.
  const std::string e = tendonError(xml);
  EXPECT_NE(e.find("tendon joint 't1' lies at 0.785398163 rad"), std::string::npos) << e;
  EXPECT_NE(e.find("where no tendon of the limb is"), std::string::npos) << e;
}

TEST(TendonJoints, NoneNamesThemByTheLoadCellConvention) {
  const std::vector<TendonJoint> joints = parseTendonJoints(urdf(kHanging, kStraight), "limb_base", kShippedAngles);
  EXPECT_TRUE(joints.empty());
  EXPECT_EQ(tendonNames(joints), kDefaultTendonNames);
  EXPECT_EQ(kDefaultTendonNames[0], "tendon1");
}

TEST(TendonJoints, BadJointsAreClearErrors) {
  std::string e = tendonError(withTendons({"a", "b", "c"}, {"0 0.02 0", "0 0 0.02", "0 -0.02 0"}));
  EXPECT_NE(e.find("3 prismatic joints below 'limb_base'"), std::string::npos) << e;
  e = tendonError(withTendons({"a", "b", "c", "d"}, {"0 0.02 0", "0 0 0.02", "0.1 0 0", "0 0 -0.02"}));
  EXPECT_NE(e.find("tendon joint 'c' has its origin on the axis"), std::string::npos) << e;
  e = tendonError(withTendons({"a", "b", "c", "d"}, {"0 0.02 0", "0 0 0.02", "0 0.03 0", "0 0 -0.02"}));
  EXPECT_NE(e.find("where another joint is"), std::string::npos) << e;
  EXPECT_NE(tendonError("<robot name=\"x\"><link name=\"world\"></robot>").find("not a valid URDF"), std::string::npos);
  try {
    parseTendonJoints(withTendons({"a", "b", "c", "d"}, kOnAxes), "base", kShippedAngles);
    FAIL() << "no error";
  } catch (const DescriptionError& error) {
    EXPECT_NE(std::string(error.what()).find("no link 'base'"), std::string::npos) << error.what();
  }
}
