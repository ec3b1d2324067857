// Validation of limb_sim_node's parameter set (loading from the parameter server is covered by the rostests).
#include "kt_cosserat_sim/limb_sim_parameters.hpp"

#include <gtest/gtest.h>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::limb_sim;

TEST(LimbSimParameters, DefaultsAreTheSpecification) {
  const LimbSimParameters p;
  EXPECT_FALSE(p.validate().has_value()) << *p.validate();
  EXPECT_EQ(p.model.geometry.length, 0.6);
  EXPECT_EQ(p.model.geometry.base_diameter, 0.060);
  EXPECT_EQ(p.model.geometry.tip_diameter, 0.020);
  EXPECT_EQ(p.model.material.youngs_modulus, 70e3);
  EXPECT_EQ(p.model.environment.fluid_density, 1000.0);
  EXPECT_EQ(p.model.max_tension, 10.0);
  EXPECT_EQ(p.world_frame, "world");
  EXPECT_EQ(p.base_frame, "limb_base");
  EXPECT_EQ(p.tip_frame, "limb_tip");
  EXPECT_EQ(p.solver_kind, SolverKind::kTwoStage);
}

TEST(LimbSimParameters, ProblemsAreNamed) {
  auto problem = [](auto change) {
    LimbSimParameters p;
    change(p);
    const auto v = p.validate();
    return v ? *v : std::string();
  };
  EXPECT_NE(problem([](LimbSimParameters& p) { p.model.geometry.length = -1.0; }).find("length"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.solver.nodes = 1; }).find("nodes"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.publish_rate = -5.0; }).find("publish_rate"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.tip_frame = "/limb_tip"; }).find("tip_frame"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.tip_frame = "limb_base"; }).find("different"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.tube_sides = 2; }).find("tube_sides"), std::string::npos);
  EXPECT_TRUE(problem([](LimbSimParameters& p) { p.publish_rate = 0.0; }).empty());
}

TEST(LimbSimParameters, EnumNames) {
  EXPECT_STREQ(toString(SolverKind::kShooting), "shooting");
  EXPECT_STREQ(toString(SolverKind::kTwoStage), "two_stage");
  EXPECT_STREQ(toString(AxialLaw::kExtensible), "extensible");
  EXPECT_STREQ(toString(AxialLaw::kInextensible), "inextensible");
}

TEST(LimbSimParameters, YamlOfTheDefaultsReadsBackAsFloats) {
  const std::string yaml = toYaml(LimbSimParameters{});
  EXPECT_NE(yaml.find("geometry:\n  length: 0.6\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  youngs_modulus: 70000.0\n"), std::string::npos) << yaml;  // "70000" would be an int
  EXPECT_NE(yaml.find("  tendon_angles: [0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469]\n"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("  gravity_direction: [1.0, 0.0, 0.0]\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("axial_law: inextensible\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("  method: two_stage\n"), std::string::npos) << yaml;
  // YAML 1.1 floats need a dot and a signed exponent: 1.0e-10, never 1e-10.
  const auto tolerance = yaml.find("  tolerance: ");
  ASSERT_NE(tolerance, std::string::npos);
  const std::string value = yaml.substr(tolerance + 13, yaml.find('\n', tolerance) - tolerance - 13);
  EXPECT_NE(value.find('.'), std::string::npos) << value;
  EXPECT_EQ(std::stod(value), SolverOptions{}.tolerance);
}
