// The limb file (limb_file.hpp): defaults, exact round trip, the errors a user can make, the numbers as rosparam
// reads them, refused paths, and the comparison of two limbs.
#include "kt_cosserat_sim/limb_file.hpp"

#include "kt_cosserat_sim/limb_file_fields.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"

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
    limb.solver.nodes = 2 + static_cast<int>(random() % (kMaxShootingNodes - 1));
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

// yaml-cpp keeps both maps of a section written twice and the reader used to merge them; rosparam keeps the last,
// so a node and kt_forward disagreed on one file. Both refuse it now (the nodes read the file with this reader).
TEST(LimbFile, ASectionWrittenTwiceIsRefused) {
  const std::string twice =
      "geometry:\n  length: 0.6\nmaterial:\n  youngs_modulus: 87500.0\ngeometry:\n  tendon_offset_tip: 0.003\n";
  const std::string error = parseError(twice);
  EXPECT_TRUE(contains(error, "limb.yaml: geometry: duplicate section (write its keys in one geometry:) (line 5)"))
      << error;
  EXPECT_TRUE(contains(parseError("solver:\nsolver:\n  nodes: 30\n"), "solver: duplicate section")) << "empty first";
  EXPECT_TRUE(contains(parseError("geometry: {length: 0.6}\ngeometry: {length: 0.6}\n"), "duplicate section"));
  // Duplicate keys inside a section, at the top level, and a key given both ways, are refused too.
  EXPECT_TRUE(contains(parseError("tendon_friction: 0.1\ntendon_friction: 0.2\n"), "tendon_friction: duplicate key"));
  EXPECT_TRUE(contains(parseError("geometry: {length: 0.6, length: 0.5}\n"), "geometry/length: duplicate key"));
  EXPECT_TRUE(contains(parseError("geometry:\n  length: 0.6\ngeometry/length: 0.5\n"), "duplicate key"));
  // After the refusals a good file gets its normal answer.
  EXPECT_EQ(
      parseLimbYaml("geometry:\n  length: 0.6\n  tendon_offset_tip: 0.003\n", "x").model.geometry.tendon_offset_tip,
      0.003);
}

// Any finite non-zero vector is a direction: (1e300, 0, 0) once passed validation and its norm overflowed, so that
// gravity silently became zero.
TEST(LimbFile, GravityDirectionIsAnyFiniteNonZeroVector) {
  for (const char* direction : {"[1.0e+300, 0, 0]", "[1.0e-300, 0, 0]", "[4.9e-324, 0, 0]", "[2.0, 0.0, 0.0]"}) {
    const LimbFile limb = parseLimbYaml("environment:\n  gravity_direction: " + std::string(direction) + "\n", "x");
    EXPECT_EQ(limb.model.environment.gravityUnit(), Eigen::Vector3d::UnitX()) << direction;
    EXPECT_EQ(TaperedRod(limb.model).gravityDirection(), Eigen::Vector3d::UnitX()) << direction;
  }
  const LimbFile mixed = parseLimbYaml("environment:\n  gravity_direction: [1.0e+300, -1.0e+300, 0]\n", "x");
  EXPECT_TRUE(mixed.model.environment.gravityUnit().isApprox(Eigen::Vector3d(1, -1, 0).normalized(), 1e-15));
  EXPECT_TRUE(contains(parseError("environment:\n  gravity_direction: [0, 0, 0]\n"),
                       "gravity_direction = (0, 0, 0) must be a finite non-zero vector"));
  EXPECT_TRUE(contains(parseError("environment:\n  gravity_direction: [.inf, 0, 0]\n"),
                       "gravity_direction = (inf, 0, 0) must be a finite non-zero vector"));
  // Without gravity the direction is not used: a zero vector is then allowed, as before.
  EXPECT_TRUE(parseError("environment:\n  gravity: 0\n  gravity_direction: [0, 0, 0]\n").empty());
}

// A tolerance below what double precision reaches, with a huge iteration count, ran kt_forward without end.
TEST(LimbFile, SolverStoppingRuleIsBounded) {
  const std::string endless = parseError("solver: {tolerance: 1.0e-300, max_iterations: 2147483647}\n");
  EXPECT_TRUE(contains(endless, "invalid limb: solver: tolerance = 1e-300 must be in [1e-12, 0.001] N m")) << endless;
  EXPECT_TRUE(contains(parseError("solver: {max_iterations: 2147483647}\n"),
                       "solver: max_iterations = 2147483647 must be in [1, 1000]"));
  EXPECT_TRUE(contains(parseError("solver: {max_iterations: 0}\n"), "max_iterations = 0"));
  EXPECT_TRUE(contains(parseError("solver: {tolerance: 1.0}\n"), "tolerance = 1 must be in"));
  EXPECT_TRUE(contains(parseError("solver: {tolerance: .nan}\n"), "tolerance = nan must be in"));
  for (const char* method : {"two_stage", "shooting"}) {
    const LimbFile edges =
        parseLimbYaml(std::string("solver: {method: ") + method + ", tolerance: 1.0e-12, max_iterations: 1000}\n", "x");
    EXPECT_EQ(edges.solver.tolerance, kMinSolverTolerance);
    EXPECT_EQ(edges.solver.max_iterations, kMaxSolverIterations);
    EXPECT_EQ(parseLimbYaml(std::string("solver: {method: ") + method + ", tolerance: 0.001}\n", "x").solver.tolerance,
              kMaxSolverTolerance);
  }
  // The shooting solver's cost grows with the nodes; its iteration limits are fixed.
  EXPECT_TRUE(contains(parseError("solver: {method: shooting, nodes: 1001}\n"),
                       "solver/method shooting takes at most 1000 nodes, solver/nodes is 1001"));
  EXPECT_EQ(parseLimbYaml("solver: {method: shooting, nodes: 1000}\n", "x").solver.nodes, kMaxShootingNodes);
  EXPECT_EQ(parseLimbYaml("solver: {nodes: 10000}\n", "x").solver.nodes, kMaxSolverNodes);
  EXPECT_TRUE(contains(parseError("solver: {nodes: 10001}\n"), "nodes = 10001 must be in [2, 10000]"));
}

// The number in a range error reads back to the value refused: 1.0000000000000002 printed as 1 said "1 must be in
// [0, 1]".
TEST(LimbFile, RangeErrorsPrintTheValueExactly) {
  EXPECT_TRUE(contains(parseError("tendon_friction: 1.0000000000000002\n"),
                       "tendon_friction = 1.0000000000000002 must be in [0, 1]"));
  EXPECT_TRUE(contains(parseError("material:\n  poisson_ratio: 0.50000000000000011\n"),
                       "poisson_ratio = 0.5000000000000001 must be in (-1, 0.5]"));
  EXPECT_TRUE(contains(parseError("tendon_friction: 1.5\n"), "tendon_friction = 1.5 must be in [0, 1]"));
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
  EXPECT_TRUE(contains(parseError(std::string(60000, '[')), "malformed YAML"));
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

// A flow map "{0,0,...}" of 1 MiB peaked at 489 MiB in yaml-cpp. A text over 64 KiB is refused before yaml-cpp sees
// it, and within that, one of more than 1000 nodes before yaml-cpp builds its tree.
namespace {
std::string flowMap(std::size_t bytes) {
  std::string flow = "{";
  while (flow.size() < bytes - 2) flow += "0,";
  flow.back() = '}';
  return flow;
}
}  // namespace

TEST(LimbFile, ALargeTextOrOneOfManyNodesIsRefusedBeforeYamlCppBuildsIt) {
  EXPECT_TRUE(contains(parseError(flowMap(1 << 20)), "limb.yaml: is 1048575 bytes; a limb file has at most 65536"))
      << parseError(flowMap(1 << 20)).substr(0, 200);
  EXPECT_TRUE(contains(parseError("# " + std::string(2 << 20, 'x') + "\n"), "limb.yaml: is 2097155 bytes"));
  EXPECT_TRUE(contains(parseError(flowMap(60 << 10)),
                       "limb.yaml: holds more than 1000 YAML nodes (keys, values, list entries)"))
      << parseError(flowMap(60 << 10)).substr(0, 200);
  std::string list = "geometry:\n  tendon_angles: [";
  for (int i = 0; i < 2000; ++i) list += "0, ";
  list += "0]\n";
  EXPECT_TRUE(contains(parseError(list), "more than 1000 YAML nodes")) << parseError(list).substr(0, 200);
  // A file within the bounds is read (its list has the error it deserves), and a good file after them all.
  std::string within = "geometry:\n  tendon_angles: [";
  for (int i = 0; i < 900; ++i) within += "0, ";
  within += "0]\n";
  EXPECT_TRUE(contains(parseError(within), "must have 4 entries, has 901")) << parseError(within).substr(0, 200);
  EXPECT_EQ(parseError("# " + std::string((64 << 10) - 3, 'x') + "\n"), "") << "64 KiB exactly is read";
  EXPECT_EQ(bits(readLimbFile(KT_LIMB_YAML)), bits(LimbFile{}));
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
  EXPECT_TRUE(contains(readError(big), "a limb file has at most 65536 (64 KiB)")) << readError(big);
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
