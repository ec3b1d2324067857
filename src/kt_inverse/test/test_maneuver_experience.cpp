// A ManeuverPlanner's experience (maneuver_experience.hpp, ManeuverPlanner::experience / learn): saved as text and
// read back it is the same, bit for bit, and gives another planner the same answers; a planner that learned it
// reaches a solved goal again at once; learn() keeps the newest within the memory and refuses maneuvers of another
// limb, out of the bounds, or for a planner that makes none; the reader refuses malformed and crafted files. The
// default limb in water, tendon friction 0.2.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "friction_goals.hpp"
#include "friction_limb.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/maneuver_planner.hpp"

using namespace kt_inverse;
using Eigen::Vector3d;
using Eigen::Vector4d;
using kt_cosserat_sim::FrictionState;

namespace {

using test::kSolver;
using test::withFriction;

ManeuverOptions afterTheMemory() {  // kt_ik's order: most goals answered by maneuvers, each one remembered
  ManeuverOptions o;
  o.single_first = false;
  return o;
}

// A planner's answers to `goals` in turn, each from the state the previous answer left (a limb of its own).
std::vector<RefineResult> solve(ManeuverPlanner& planner, const kt_cosserat_sim::LimbModel& model,
                                const std::vector<Vector3d>& goals) {
  std::vector<RefineResult> answers;
  auto limb = kt_cosserat_sim::makeForwardSolver(model, kSolver);
  Vector4d previous = Vector4d::Zero();
  for (const Vector3d& goal : goals) {
    const RefineResult r = planner.plan(goal, previous, previous, limb->frictionState());
    for (const Vector4d& T : r.approach) limb->solve(T);
    limb->solve(r.tensions);
    previous = r.tensions;
    answers.push_back(r);
  }
  return answers;
}

std::vector<Vector3d> frictionGoals(const kt_cosserat_sim::LimbModel& model, unsigned seed, int count) {
  test::FrictionGoals source(model, seed);
  std::vector<Vector3d> goals;
  for (int k = 0; k < count; ++k) goals.push_back(source.next());
  return goals;
}

bool sameBits(const SolvedManeuver& a, const SolvedManeuver& b) {
  return a.release == b.release && a.overshoot == b.overshoot && a.tip == b.tip && a.jacobian == b.jacobian;
}

// The experience of a planner that solved 9 goals of other histories (seed 5).
const std::vector<SolvedManeuver>& someExperience() {
  static const std::vector<SolvedManeuver> experience = [] {
    const kt_cosserat_sim::LimbModel model = withFriction(0.2);
    ManeuverPlanner planner(model, kSolver, RefinerOptions{}, afterTheMemory());
    solve(planner, model, frictionGoals(model, 5, 9));
    return planner.experience();
  }();
  return experience;
}

std::string problemOf(const std::string& text) {
  std::istringstream in(text);
  try {
    parseExperience(in, "x.csv");
  } catch (const ExperienceError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Saved and read back, the experience is the same bit for bit; two planners that learned the original and the read
// copy answer later goals identically, and a goal the experience holds is reached again from its first start.
TEST(ManeuverExperience, SavedAndReadBackItGivesAnotherPlannerTheSameAnswers) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const std::vector<SolvedManeuver>& experience = someExperience();
  ASSERT_GE(experience.size(), 5u);
  std::istringstream text(formatExperience(experience));
  const std::vector<SolvedManeuver> read = parseExperience(text, "saved");
  ASSERT_EQ(experience.size(), read.size());
  for (std::size_t k = 0; k < read.size(); ++k) EXPECT_TRUE(sameBits(experience[k], read[k])) << "maneuver " << k;

  ManeuverPlanner original(model, kSolver, RefinerOptions{}, afterTheMemory());
  ManeuverPlanner copy(model, kSolver, RefinerOptions{}, afterTheMemory());
  ASSERT_EQ(std::nullopt, original.learn(experience));
  ASSERT_EQ(std::nullopt, copy.learn(read));
  const std::vector<Vector3d> later = frictionGoals(model, 6, 4);
  const std::vector<RefineResult> a = solve(original, model, later), b = solve(copy, model, later);
  for (std::size_t k = 0; k < later.size(); ++k) {
    EXPECT_EQ(a[k].tensions, b[k].tensions) << "goal " << k;
    EXPECT_EQ(a[k].tip, b[k].tip) << "goal " << k;
    EXPECT_EQ(a[k].solves, b[k].solves) << "goal " << k;
  }

  // The tip of a remembered maneuver, from rest: its first start is on it (a pull and a release), while a planner
  // without experience searches.
  ManeuverPlanner fresh(model, kSolver, RefinerOptions{}, afterTheMemory());
  ManeuverPlanner learned(model, kSolver, RefinerOptions{}, afterTheMemory());
  ASSERT_EQ(std::nullopt, learned.learn(experience));
  const Vector3d goal = experience[experience.size() / 2].tip;
  const RefineResult with = learned.plan(goal, Vector4d::Zero(), Vector4d::Zero(), FrictionState{});
  const RefineResult without = fresh.plan(goal, Vector4d::Zero(), Vector4d::Zero(), FrictionState{});
  EXPECT_TRUE(with.reachable);
  EXPECT_TRUE(without.reachable);
  EXPECT_LE(with.solves, 4) << "without experience: " << without.solves;
  EXPECT_GT(without.solves, with.solves);
}

// experience() lists the solved maneuvers oldest first; learn() appends in order and keeps the newest `memory` of
// them; forget() empties it.
TEST(ManeuverExperience, LearnKeepsTheNewestWithinTheMemoryOldestFirst) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const std::vector<SolvedManeuver>& experience = someExperience();
  ManeuverOptions small = afterTheMemory();
  small.memory = 3;
  ManeuverPlanner planner(model, kSolver, RefinerOptions{}, small);
  ASSERT_EQ(std::nullopt, planner.learn(experience));
  const std::vector<SolvedManeuver> kept = planner.experience();
  ASSERT_EQ(3u, kept.size());
  for (std::size_t k = 0; k < 3; ++k) EXPECT_TRUE(sameBits(experience[experience.size() - 3 + k], kept[k])) << k;
  // Two more: the two oldest go.
  ASSERT_EQ(std::nullopt, planner.learn({experience[0], experience[1]}));
  const std::vector<SolvedManeuver> after = planner.experience();
  ASSERT_EQ(3u, after.size());
  EXPECT_TRUE(sameBits(experience.back(), after[0]));
  EXPECT_TRUE(sameBits(experience[0], after[1]));
  EXPECT_TRUE(sameBits(experience[1], after[2]));
  planner.forget();
  EXPECT_TRUE(planner.experience().empty());
  EXPECT_EQ(std::nullopt, planner.learn({}));
}

// Maneuvers of another limb (friction 0.3, a longer limb), out of the bounds or not finite, and a planner that makes
// no maneuvers: refused with the reason, nothing learned.
TEST(ManeuverExperience, LearnRefusesAnotherLimbsManeuversAndOnesOutOfTheBounds) {
  const std::vector<SolvedManeuver>& experience = someExperience();
  const auto refusal = [](const kt_cosserat_sim::LimbModel& model, const std::vector<SolvedManeuver>& maneuvers,
                          const ManeuverOptions& options = ManeuverOptions{}) {
    ManeuverPlanner planner(model, kSolver, RefinerOptions{}, options);
    const std::optional<std::string> problem = planner.learn(maneuvers);
    EXPECT_TRUE(planner.experience().empty());
    return problem.value_or("");
  };
  EXPECT_NE(std::string::npos, refusal(withFriction(0.3), experience).find("is not of this limb: its tip solved"));
  kt_cosserat_sim::LimbModel longer = withFriction(0.2);
  longer.geometry.length *= 1.01;
  EXPECT_NE(std::string::npos, refusal(longer, experience).find("is not of this limb"));

  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  std::vector<SolvedManeuver> bad = experience;
  bad[2].overshoot(1) = model.max_tension;  // F + O above T_max
  bad[2].release(1) = 0.5;
  EXPECT_NE(std::string::npos, refusal(model, bad).find("maneuver 3 is not within the limb's bounds"));
  bad = experience;
  bad[0].release(3) = -1e-9;
  EXPECT_NE(std::string::npos, refusal(model, bad).find("maneuver 1 is not within"));
  bad = experience;
  bad.back().jacobian(2, 7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(std::string::npos, refusal(model, bad).find("every number finite"));

  EXPECT_NE(std::string::npos, refusal(withFriction(0.0), experience).find("no tendon friction"));
  ManeuverOptions off;
  off.enabled = false;
  EXPECT_NE(std::string::npos, refusal(model, experience, off).find("maneuvers are off"));
}

// The reader: the header row is required, every row is 35 finite numbers with no negative tension, comments and
// blank lines are skipped, at most kMaxExperienceManeuvers rows; the file must be a regular file.
TEST(ManeuverExperience, TheReaderRefusesMalformedAndCraftedFiles) {
  const std::string text = formatExperience(someExperience());
  const std::string header = text.substr(text.find("F1,"), text.find('\n', text.find("F1,")) - text.find("F1,") + 1);
  const std::string row = text.substr(text.rfind('\n', text.size() - 2) + 1);
  std::istringstream with_comments("# saved\n\n" + header + "# a comment\n" + row + "\n");
  EXPECT_EQ(1u, parseExperience(with_comments, "x.csv").size());

  EXPECT_NE(std::string::npos, problemOf(row).find("x.csv"));  // no header row
  EXPECT_NE(std::string::npos, problemOf("").find("x.csv"));
  EXPECT_EQ("x.csv:2: expected 35 comma-separated numbers, got 3 fields", problemOf(header + "1,2,3\n"));
  std::string nan_row = row;
  nan_row.replace(0, nan_row.find(','), "nan");
  EXPECT_EQ("x.csv:2: F1 ('nan') is not a finite number", problemOf(header + nan_row));
  std::string negative = row;
  negative.replace(0, negative.find(','), "-0.5");
  EXPECT_EQ("x.csv:2: F1 (-0.5 N) is negative", problemOf(header + negative));
  std::string word = row;
  word.replace(row.rfind(',') + 1, std::string::npos, "x\n");
  EXPECT_EQ("x.csv:2: dz_dO4 ('x') is not a finite number", problemOf(header + word));
  EXPECT_NE(std::string::npos, problemOf(header + std::string(100000, '1') + "\n").find("x.csv:2:"));

  std::string zeros = "0";
  for (int k = 1; k < 35; ++k) zeros += ",0";
  zeros += '\n';
  std::string many = header;
  many.reserve(header.size() + (kMaxExperienceManeuvers + 1) * zeros.size());
  for (std::size_t k = 0; k <= kMaxExperienceManeuvers; ++k) many += zeros;
  EXPECT_EQ("x.csv:" + std::to_string(kMaxExperienceManeuvers + 2) + ": more than " +
                std::to_string(kMaxExperienceManeuvers) + " maneuvers",
            problemOf(many));

  const auto fileProblem = [](const std::string& path) {
    try {
      readExperienceFile(path);
    } catch (const ExperienceError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ("/dev/null: not a regular file", fileProblem("/dev/null"));
  EXPECT_EQ("/nonexistent/m.csv: no such file", fileProblem("/nonexistent/m.csv"));
  const std::string path = ::testing::TempDir() + "test_maneuver_experience.csv";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(nullptr, f);
  std::fputs(text.c_str(), f);
  std::fclose(f);
  EXPECT_EQ(someExperience().size(), readExperienceFile(path).size());
  std::remove(path.c_str());
}
