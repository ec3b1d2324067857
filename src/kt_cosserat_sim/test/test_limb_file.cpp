// The limb file (limb_file.hpp): defaults, exact round trip, the errors a user can make, the numbers as rosparam
// reads them, refused paths, and the comparison of two limbs.
#include "kt_cosserat_sim/limb_file.hpp"

#include "kt_cosserat_sim/limb_file_fields.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace kt_cosserat_sim;

namespace {

// Every field of a limb file as (key, bit pattern): lists element by element, choices by name.
struct BitCollector {
  std::vector<std::pair<std::string, std::uint64_t>> fields;
  void add(const std::string& key, double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    fields.emplace_back(key, bits);
  }
  void real(const char* key, double value) { add(key, value); }
  void integer(const char* key, int value) { fields.emplace_back(key, static_cast<std::uint64_t>(value)); }
  void reals(const char* key, const double* values, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) add(std::string(key) + "[" + std::to_string(i) + "]", values[i]);
  }
  template <typename Enum, std::size_t N>
  void choice(const char* key, Enum value, const EnumName<Enum> (&names)[N]) {
    fields.emplace_back(std::string(key) + "=" + nameOf(value, names), 0);
  }
};

std::vector<std::pair<std::string, std::uint64_t>> bits(const LimbFile& limb) {
  BitCollector collector;
  visitLimbFields(limb.model, limb.solver, limb.solver_kind, collector);
  return collector.fields;
}

// The message of the LimbFileError that parsing `text` throws; empty when it parses.
std::string parseError(const std::string& text) {
  try {
    parseLimbYaml(text, "limb.yaml");
  } catch (const LimbFileError& e) {
    return e.what();
  }
  return {};
}

std::string readError(const std::string& path) {
  try {
    readLimbFile(path);
  } catch (const LimbFileError& e) {
    return e.what();
  }
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/test_limb_file.XXXXXX";
    path_ = mkdtemp(pattern);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << content;
    return p;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

TEST(LimbFile, AnEmptyFileIsTheLibrarysDefaults) {
  EXPECT_EQ(bits(parseLimbYaml("", "empty")), bits(LimbFile{}));
  EXPECT_EQ(bits(parseLimbYaml("# only a comment\n", "comment")), bits(LimbFile{}));
  EXPECT_EQ(bits(parseLimbYaml(toLimbYaml(LimbFile{}), "defaults")), bits(LimbFile{}));
}

TEST(LimbFile, TheShippedConfigIsTheLibrarysDefaults) {
  const LimbFile shipped = readLimbFile(KT_LIMB_YAML);
  EXPECT_EQ(bits(shipped), bits(LimbFile{}));
  EXPECT_TRUE(compareLimbModels(shipped.model, LimbModel{}, 0.0).empty());
}

TEST(LimbFile, RandomLimbsRoundTripBitForBit) {
  std::mt19937_64 random(20261216);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Values over many decades, with full 53-bit mantissas: the decimal writer must be exact, not merely close.
  auto scaled = [&](double typical) {
    return typical * std::pow(10.0, 4.0 * unit(random) - 2.0) * (1.0 + unit(random));
  };
  for (int trial = 0; trial < 200; ++trial) {
    LimbFile limb;
    LimbGeometry& g = limb.model.geometry;
    g.length = scaled(0.6);
    g.base_diameter = scaled(0.06);
    g.tip_diameter = scaled(0.02);
    g.tendon_offset_base = 0.499 * g.base_diameter * unit(random);
    g.tendon_offset_tip = 0.499 * g.tip_diameter * unit(random);
    for (double& angle : g.tendon_angle) angle = 20.0 * unit(random) - 10.0;
    limb.model.material.youngs_modulus = scaled(70e3);
    limb.model.material.poisson_ratio = 1.49 * unit(random) - 0.99;
    limb.model.material.density = scaled(1070.0);
    limb.model.environment.fluid_density = trial % 7 == 0 ? 0.0 : scaled(1000.0);
    limb.model.environment.gravity = trial % 5 == 0 ? 0.0 : scaled(9.81);
    limb.model.environment.gravity_direction = Eigen::Vector3d(unit(random) - 0.5, -unit(random), 1e-300);
    limb.model.axial_law = trial % 2 ? AxialLaw::kExtensible : AxialLaw::kInextensible;
    limb.model.max_tension = scaled(10.0);
    // Shooting solves the inextensible law only.
    limb.solver_kind = trial % 3 || trial % 2 ? SolverKind::kTwoStage : SolverKind::kShooting;
    limb.solver.nodes = 2 + static_cast<int>(random() % 1000);
    limb.solver.tolerance = scaled(1e-9);
    limb.solver.max_iterations = 1 + static_cast<int>(random() % 1000);
    limb.solver.min_stretch = 0.999 * unit(random) + 1e-6;
    const std::string yaml = toLimbYaml(limb);
    ASSERT_EQ(bits(parseLimbYaml(yaml, "random")), bits(limb)) << yaml;
  }
}

TEST(LimbFile, TheWrittenLayoutIsTheConfigsLayout) {
  const std::string yaml = toLimbYaml(LimbFile{});
  EXPECT_TRUE(contains(yaml, "geometry:\n  length: 0.6\n")) << yaml;
  EXPECT_TRUE(contains(yaml, "material:\n  youngs_modulus: 70000.0\n")) << yaml;
  EXPECT_TRUE(contains(yaml, "  tolerance: 1.0e-09\n")) << yaml;  // YAML 1.1: a dot and a signed exponent
  EXPECT_TRUE(contains(yaml, "\naxial_law: inextensible\nmax_tension: 10.0\nsolver:\n  method: two_stage\n")) << yaml;
  EXPECT_EQ(yamlNumber(std::nan("")), ".nan");
  EXPECT_EQ(yamlNumber(-INFINITY), "-.inf");
  EXPECT_EQ(yamlNumber(-0.0), "-0.0");
  EXPECT_EQ(yamlNumber(5e-324), "5.0e-324");
}

TEST(LimbFile, AbsentKeysKeepTheirDefaults) {
  const LimbFile limb = parseLimbYaml("material:\n  youngs_modulus: 87500.0\nsolver:\n  method: shooting\n", "x");
  LimbFile expected;
  expected.model.material.youngs_modulus = 87500.0;
  expected.solver_kind = SolverKind::kShooting;
  EXPECT_EQ(bits(limb), bits(expected));
}

TEST(LimbFile, AnUnknownKeyIsAnErrorWithItsLine) {
  const std::string error = parseError("geometry:\n  length: 0.6\n  lenght: 0.5\n");
  EXPECT_TRUE(contains(error, "limb.yaml: geometry/lenght: unknown key")) << error;
  EXPECT_TRUE(contains(error, "(line 3)")) << error;
  EXPECT_TRUE(contains(parseError("geometri:\n  length: 0.6\n"), "geometri: unknown key"));
  // The node's own keys are named as such: the old combined limb.yaml, or limb_sim.yaml given as a limb file.
  EXPECT_TRUE(contains(parseError("publish_rate: 20.0\n"), "limb_sim.yaml")) << parseError("publish_rate: 20.0\n");
  EXPECT_TRUE(contains(parseError("markers:\n  tube_sides: 16\n"), "limb_sim_node"));
}

TEST(LimbFile, WrongTypesAreNamed) {
  EXPECT_TRUE(contains(parseError("material:\n  youngs_modulus: soft\n"),
                       "material/youngs_modulus: must be a number, is 'soft'"));
  EXPECT_TRUE(contains(parseError("material:\n  youngs_modulus: \"70000.0\"\n"), "quoted string"));
  EXPECT_TRUE(contains(parseError("material:\n  youngs_modulus: true\n"), "boolean"));
  EXPECT_TRUE(contains(parseError("material:\n  youngs_modulus:\n"), "has no value"));
  EXPECT_TRUE(contains(parseError("material:\n  youngs_modulus: [1.0]\n"), "must be a number"));
  EXPECT_TRUE(contains(parseError("axial_law: stretchy\n"), "axial_law: must be 'inextensible' or 'extensible'"));
  EXPECT_TRUE(contains(parseError("solver:\n  method: 2\n"), "'two_stage' or 'shooting', is '2'"));
  EXPECT_TRUE(contains(parseError("solver:\n  nodes: 25.5\n"), "solver/nodes: must be an integer"));
  EXPECT_TRUE(contains(parseError("geometry: 0.6\n"), "geometry: must be a map"));
  EXPECT_TRUE(contains(parseError("- 1\n- 2\n"), "must be a map of keys"));
  EXPECT_TRUE(contains(parseError("geometry:\n  length: 0.6\n  length: 0.7\n"), "duplicate key"));
  EXPECT_TRUE(contains(parseError("a: 1\n---\nb: 2\n"), "more than one YAML document"));
}

TEST(LimbFile, AListMustHaveItsLength) {
  EXPECT_TRUE(contains(parseError("geometry:\n  tendon_angles: [0.0, 1.0, 2.0]\n"),
                       "geometry/tendon_angles: must have 4 entries, has 3"));
  EXPECT_TRUE(contains(parseError("environment:\n  gravity_direction: 1.0\n"), "must be a list of 3 numbers"));
  EXPECT_TRUE(contains(parseError("geometry:\n  tendon_angles: [0.0, 1.0, x, 3.0]\n"), "tendon_angles[2]"));
}

TEST(LimbFile, AnInvalidLimbIsRefusedByValidate) {
  const std::string error = parseError("material:\n  youngs_modulus: -70000.0\n");
  EXPECT_TRUE(contains(error, "invalid limb")) << error;
  EXPECT_TRUE(contains(error, "youngs_modulus = -70000 must be positive")) << error;
  EXPECT_TRUE(contains(parseError("geometry:\n  tendon_offset_tip: 0.02\n"), "inside the tip cross-section"));
  EXPECT_TRUE(contains(parseError("solver:\n  nodes: 1\n"), "invalid limb: solver: nodes = 1"));
  EXPECT_TRUE(contains(parseError("axial_law: extensible\nsolver:\n  method: shooting\n"),
                       "shooting implements the inextensible axial law only"));
  EXPECT_TRUE(contains(parseError("geometry:\n  length: .nan\n"), "length = nan"));
  EXPECT_TRUE(contains(parseError("tendon_friction: 1.5\n"), "tendon_friction = 1.5 must be in [0, 1]"));
  EXPECT_TRUE(contains(parseError("tendon_friction: 0.2\nsolver:\n  method: shooting\n"),
                       "shooting implements frictionless tendons only"));
}

TEST(LimbFile, TendonFrictionIsReadAndWritten) {
  LimbFile expected;
  expected.model.tendon_friction = 0.2;
  EXPECT_EQ(bits(parseLimbYaml("tendon_friction: 0.2\n", "x")), bits(expected));
  EXPECT_TRUE(contains(toLimbYaml(expected), "\ntendon_friction: 0.2\naxial_law: inextensible\n"));
}

TEST(LimbFile, MalformedYamlIsAnError) {
  EXPECT_TRUE(contains(parseError("geometry: [1, 2\n"), "limb.yaml: malformed YAML"));
  EXPECT_TRUE(contains(parseError("geometry:\n  length: 0.6\n bad indent: 1\n"), "malformed YAML"));
  // yaml-cpp's LoadAll loops on a lone comma, collecting empty documents until memory runs out (fuzz_limb_file).
  EXPECT_FALSE(parseError(",").empty());
  EXPECT_FALSE(parseError("geometry:\n  length: 0.6\n,\n").empty());
  // Deep nesting is refused by yaml-cpp's depth guard, not by a stack overflow.
  EXPECT_TRUE(contains(parseError(std::string(100000, '[')), "malformed YAML"));
}

TEST(LimbFile, NumbersAreReadAsRosparamReadsThem) {
  auto modulus = [](const std::string& value) {
    return parseLimbYaml("material:\n  youngs_modulus: " + value + "\n", "x").model.material.youngs_modulus;
  };
  EXPECT_EQ(modulus("70000"), 70000.0);  // an int where a float is meant: roscpp reads it as a double too
  EXPECT_EQ(modulus("7.0e+4"), 70000.0);
  EXPECT_EQ(modulus("70_000.0"), 70000.0);
  EXPECT_EQ(modulus("0x11170"), 70000.0);
  EXPECT_EQ(modulus("!!float 7e4"), 70000.0);
  // YAML 1.1 reads 70e3 and 1e-9 as strings: rosparam would give the node a string, so the file is refused too,
  // with the spelling that works.
  const std::string error = parseError("material:\n  youngs_modulus: 70e3\n");
  EXPECT_TRUE(contains(error, "'70e3' is a string, not a number, in YAML 1.1")) << error;
  EXPECT_TRUE(contains(error, "70000.0")) << error;
  const LimbFile angles = parseLimbYaml("geometry:\n  tendon_angles: [0.0, deg(90), rad(pi), !degrees 270]\n", "x");
  const LimbFile defaults;
  for (int i = 0; i < kTendonCount; ++i) {
    EXPECT_NEAR(angles.model.geometry.tendon_angle[i], defaults.model.geometry.tendon_angle[i], 1e-15) << i;
  }
  const LimbFile expressions =
      parseLimbYaml("geometry:\n  tendon_angles: [0, rad(3*pi/2 - pi), !radians (2 * pi) / 2, 0]\n", "x");
  EXPECT_NEAR(expressions.model.geometry.tendon_angle[1], M_PI / 2, 1e-15);
  EXPECT_NEAR(expressions.model.geometry.tendon_angle[2], M_PI, 1e-15);
  // rosparam's rad(...) holds no parenthesis: "rad((pi))" is a string to it, and so here.
  EXPECT_TRUE(contains(parseError("geometry:\n  tendon_angles: [0, rad((pi)), 0, 0]\n"), "must be a number"));
  EXPECT_TRUE(
      contains(parseError("geometry:\n  tendon_angles: [0, rad(__import__), 0, 0]\n"), "is not an angle in radians"));
  EXPECT_TRUE(contains(parseError("geometry:\n  tendon_angles: [0, deg(ninety), 0, 0]\n"), "not a number of degrees"));
  EXPECT_EQ(parseLimbYaml("solver:\n  nodes: 25.0\n", "x").solver.nodes, 25);
  EXPECT_EQ(parseLimbYaml("solver:\n  nodes: 0b11001\n", "x").solver.nodes, 25);
  EXPECT_TRUE(contains(parseError("solver:\n  nodes: 99999999999\n"), "must be an integer"));
}

TEST(LimbFile, OnlyASmallRegularFileIsRead) {
  TempDir dir;
  const std::string good = dir.file("good.yaml", "material:\n  youngs_modulus: 87500.0\n");
  EXPECT_EQ(readLimbFile(good).model.material.youngs_modulus, 87500.0);
  EXPECT_TRUE(contains(readError(dir.path()), "is a directory")) << readError(dir.path());
  EXPECT_TRUE(contains(readError("/dev/zero"), "/dev/zero: is not a regular file"));
  const std::string fifo = dir.path() + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(contains(readError(fifo), "is not a regular file"));  // without waiting for a writer
  const std::string big = dir.file("big.yaml", "# " + std::string(2 << 20, 'x') + "\n");
  EXPECT_TRUE(contains(readError(big), "a limb file has at most 1048576")) << readError(big);
  EXPECT_TRUE(contains(readError(dir.path() + "/missing.yaml"), "missing.yaml: cannot open: No such file"));
  const std::string bad = dir.file("bad.yaml", "geometry:\n  lenght: 0.6\n");
  EXPECT_TRUE(contains(readError(bad), bad + ": geometry/lenght: unknown key"));
}

TEST(LimbFile, ComparisonNamesEachDifferingParameter) {
  LimbModel a, b;
  EXPECT_TRUE(compareLimbModels(a, b).empty());
  b.material.youngs_modulus = 1.25 * a.material.youngs_modulus;
  b.geometry.tendon_angle[2] += 0.1;
  b.axial_law = AxialLaw::kExtensible;
  b.environment.gravity = a.environment.gravity * (1.0 + 1e-12);  // within the tolerance
  const auto differences = compareLimbModels(a, b);
  ASSERT_EQ(differences.size(), 3u);
  EXPECT_EQ(differences[0].key, "geometry/tendon_angles[2]");
  EXPECT_EQ(differences[1].key, "material/youngs_modulus");
  EXPECT_EQ(differences[1].a, 70000.0);
  EXPECT_EQ(differences[1].b, 87500.0);
  EXPECT_DOUBLE_EQ(differences[1].relative(), 0.2);
  EXPECT_EQ(differences[2].key, "axial_law");
  EXPECT_EQ(differences[2].a, 0.0);
  EXPECT_EQ(differences[2].b, 1.0);
  EXPECT_EQ(compareLimbModels(a, b, 0.0).size(), 4u);
  EXPECT_EQ(LimbParameterDifference{}.relative(), 0.0);

  const std::string text = describeDifferences(differences, "model", "limb");
  EXPECT_TRUE(contains(text, "material/youngs_modulus: 70000 (model) vs 87500 (limb), +25 %\n")) << text;
  EXPECT_TRUE(contains(text, "axial_law: 0 (model) vs 1 (limb)\n")) << text;
  EXPECT_EQ(describeDifferences({}, "a", "b"), "");
}
