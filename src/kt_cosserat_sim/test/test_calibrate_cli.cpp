// kt_calibrate end to end: the flags, a small CSV, bags written by the test (TendonForces + PoseStamped in world
// with the mount fitted, JointState + LimbState in limb_base), tendon friction from a CSV and a bag in time order,
// the outputs and the exit statuses.
#include "calibrate_cli.hpp"
#include "kt_common/testing/file_patch.hpp"
#include "kt_cosserat_sim/limb_description.hpp"
#include "kt_common/testing/run_process.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace kt_cosserat_sim {
namespace cli {
namespace {

std::string temporaryDirectory() {
  char directory[] = "/tmp/test_calibrate_cli.XXXXXX";
  EXPECT_NE(nullptr, mkdtemp(directory));
  return directory;
}

kt_common::ProcessResult calibrate(const std::string& args) {
  return kt_common::runProcess(std::string("'") + KT_CALIBRATE_BINARY + "' " + args, "");
}

LimbFile stiffer() {
  LimbFile truth;
  truth.model.material.youngs_modulus *= 1.25;
  return truth;
}

struct Measurement {
  Tensions tensions;
  Eigen::Vector3d tip;  // limb_base, noise-free
};

std::vector<Measurement> measure(const LimbFile& truth, int count, unsigned seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> tension(0.0, 5.0);
  const auto solver = makeForwardSolver(truth.model, truth.solver, truth.solver_kind);
  std::vector<Measurement> measurements;
  for (int k = 0; k < count; ++k) {
    Measurement m;
    for (int i = 0; i < kTendonCount; ++i) m.tensions(i) = tension(random);
    const RodSolution solution = solver->solve(m.tensions);
    EXPECT_TRUE(solution.converged);
    m.tip = solution.tipPosition();
    measurements.push_back(m);
  }
  return measurements;
}

std::string writeCsv(const std::string& path, const std::vector<Measurement>& measurements) {
  std::ofstream out(path);
  out << "# test samples\nT1,T2,T3,T4,x,y,z\n" << std::setprecision(17);
  for (const Measurement& m : measurements) {
    out << m.tensions(0) << "," << m.tensions(1) << "," << m.tensions(2) << "," << m.tensions(3) << "," << m.tip.x()
        << "," << m.tip.y() << "," << m.tip.z() << "\n";
  }
  return path;
}

Eigen::Isometry3d hangingMount() {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.05, -0.1, 1.0);
  mount.linear() =
      (Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  return mount;
}

// A recording of holds of 2 s: the command at the start of each hold, the tip at 20 Hz; for the first 0.3 s after
// a change the tip is still where the previous hold left it, which the settle time must skip.
void writeBag(const std::string& path, const std::vector<Measurement>& measurements, bool joint_state,
              const Eigen::Isometry3d& mount, const std::string& frame) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double hold = 2.0;
  for (std::size_t k = 0; k < measurements.size(); ++k) {
    const double start = 1.0 + hold * static_cast<double>(k);
    const Measurement& m = measurements[k];
    if (joint_state) {
      // Measured tensions: one message per tip, with load-cell noise well inside the tolerance.
      for (int j = 0; j < 40; ++j) {
        sensor_msgs::JointState state;
        state.name = {"tendon3", "tendon1", "tendon2", "tendon4"};  // by name, in any order
        const double wiggle = (j % 2 ? 1e-3 : -1e-3);
        state.effort = {m.tensions(2) + wiggle, m.tensions(0), m.tensions(1), m.tensions(3)};
        bag.write("/kt/tendon_states", ros::Time(start + 0.05 * j), state);
      }
    } else {
      kt_msgs::TendonForces command;
      for (int i = 0; i < kTendonCount; ++i) command.tension[static_cast<std::size_t>(i)] = m.tensions(i);
      bag.write("/kt/tendon_command", ros::Time(start), command);
    }
    for (int j = 0; j < 40; ++j) {
      const double t = start + 0.05 * j + 0.01;
      const Measurement& shown = t - start < 0.3 && k > 0 ? measurements[k - 1] : m;
      const Eigen::Vector3d tip = mount * shown.tip;
      if (joint_state) {
        kt_msgs::LimbState state;
        state.header.frame_id = frame;
        state.tip_pose.position.x = tip.x();
        state.tip_pose.position.y = tip.y();
        state.tip_pose.position.z = tip.z();
        bag.write("/kt/limb_state", ros::Time(t), state);
      } else {
        geometry_msgs::PoseStamped pose;
        pose.header.frame_id = frame;
        pose.pose.position.x = tip.x();
        pose.pose.position.y = tip.y();
        pose.pose.position.z = tip.z();
        pose.pose.orientation.w = 1.0;
        bag.write("/kt/mocap/tip", ros::Time(t), pose);
      }
    }
  }
  bag.close();
}

TEST(CalibrateArgs, InputsFitListAndOutputs) {
  EXPECT_NE(parseCalibrateArgs({"--fit", "youngs_modulus"}).error.find("exactly one of --csv"), std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--bag", "b", "--fit", "youngs_modulus"}).error, "");
  EXPECT_NE(parseCalibrateArgs({"--csv", "a"}).error.find("--fit LIST is required"), std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--fit", "stiffness"}).error.find("unknown parameter 'stiffness'"),
            std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--fit", "density", "--loss", "huber"}).error.find("--loss"),
            std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--fit", "density", "--urdf-out", "m.urdf"}).error.find("mount"),
            std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--fit", "density", "--threads", "0"}).error.find("--threads"),
            std::string::npos);
  EXPECT_NE(parseCalibrateArgs({"--csv", "a", "--fit", "density", "--settle", "-1"}).error.find("--settle"),
            std::string::npos);
  const CalibrateArgs good = parseCalibrateArgs({"--csv=a", "--fit", "density,mount", "--loss", "cauchy:0.001",
                                                 "--threads", "2", "--gravity", "0", "--urdf-out", "m.urdf"});
  ASSERT_EQ(good.error, "");
  EXPECT_EQ(good.options.csv, "a");
  EXPECT_EQ(good.options.fit.threads, 2);
  EXPECT_EQ(good.options.fit.loss.kind, calibration::LossKind::kCauchy);
  EXPECT_EQ(good.options.model.model().environment.gravity, 0.0);
}

TEST(CalibrateCli, FitsACsvAndWritesTheLimbFileAndReport) {
  const std::string dir = temporaryDirectory();
  const LimbFile truth = stiffer();
  const std::string csv = writeCsv(dir + "/samples.csv", measure(truth, 12, 1));
  const kt_common::ProcessResult run = calibrate("--csv '" + csv + "' --fit youngs_modulus --out '" + dir +
                                      "/fitted.yaml' --report '" + dir + "/report.csv'");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("material/youngs_modulus"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("tip error before: mean"), std::string::npos);
  EXPECT_NE(run.out.find("tip error after:  mean 0.000 mm"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("iteration   0: cost"), std::string::npos) << run.err;
  const LimbFile fitted = readLimbFile(dir + "/fitted.yaml");
  EXPECT_NEAR(fitted.model.material.youngs_modulus, truth.model.material.youngs_modulus, 1.0);
  const std::string report = kt_common::readWholeFile(dir + "/report.csv");
  EXPECT_EQ(std::count(report.begin(), report.end(), '\n'), 13);
  EXPECT_EQ(report.rfind("sample,source,T1,T2,T3,T4,x,y,z,used,error_before_mm,error_after_mm\n", 0), 0u);

  // Outputs: an existing one is kept without --force (before any work); never an input.
  const kt_common::ProcessResult again = calibrate("--csv '" + csv + "' --fit youngs_modulus --out '" + dir + "/fitted.yaml'");
  EXPECT_EQ(again.status, 1);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(calibrate("--csv '" + csv + "' --fit youngs_modulus --force --out '" + csv + "'").status, 1);
  // Two outputs that are one file: said so, not that the file is an input.
  const kt_common::ProcessResult same =
      calibrate("--csv '" + csv + "' --fit youngs_modulus --out '" + dir + "/a' --report '" + dir + "/a'");
  EXPECT_EQ(same.status, 1);
  EXPECT_NE(same.err.find("the outputs " + dir + "/a and " + dir + "/a are the same file"), std::string::npos)
      << same.err;
  EXPECT_EQ(same.err.find("is the input"), std::string::npos) << same.err;

  // The start limb from a file: the true limb fits the noise-free tips from the start.
  std::ofstream(dir + "/truth.yaml") << toLimbYaml(truth);
  const kt_common::ProcessResult from_truth =
      calibrate("--csv '" + csv + "' --limb '" + dir + "/truth.yaml' --fit youngs_modulus");
  ASSERT_EQ(from_truth.status, 0) << from_truth.err;
  EXPECT_NE(from_truth.out.find("tip error before: mean 0.000 mm"), std::string::npos) << from_truth.out;
  // Calibrating a limb file in place needs a new name: the start limb is an input.
  EXPECT_EQ(calibrate("--csv '" + csv + "' --limb '" + dir + "/truth.yaml' --fit youngs_modulus --force --out '" + dir +
                      "/truth.yaml'")
                .status,
            1);
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, RefusesBadSamplesWithExitStatus2) {
  const std::string dir = temporaryDirectory();
  const std::string csv = writeCsv(dir + "/samples.csv", measure(stiffer(), 4, 2));
  const kt_common::ProcessResult few = calibrate("--csv '" + csv + "' --fit youngs_modulus,tendon_offset_base");
  EXPECT_EQ(few.status, 2);
  EXPECT_NE(few.err.find("refused: too few samples: 4 for 2 unknowns"), std::string::npos) << few.err;
  std::ofstream(dir + "/bad.csv") << "1 2 3 4 0.6 0 0\n1 2 3 4 0.6 0\n";
  const kt_common::ProcessResult bad = calibrate("--csv '" + dir + "/bad.csv' --fit youngs_modulus");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.csv:2: 6 fields, expected 7"), std::string::npos) << bad.err;
  const kt_common::ProcessResult missing = calibrate("--csv '" + dir + "/none.csv' --fit youngs_modulus");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.csv: cannot be read"), std::string::npos) << missing.err;
  std::ofstream(dir + "/limb.yaml") << "material:\n  youngs_modulus: -1.0\n";
  // A bad limb file is refused by the tools' shared flag parser, naming the key.
  const kt_common::ProcessResult bad_limb = calibrate("--csv '" + csv + "' --limb '" + dir + "/limb.yaml' --fit youngs_modulus");
  EXPECT_NE(bad_limb.status, 0);
  EXPECT_NE(bad_limb.err.find("youngs_modulus"), std::string::npos) << bad_limb.err;
  EXPECT_EQ(calibrate("--csv '" + csv + "' --fit youngs_modulus --max-tension 1").status, 2)
      << "tensions above the start limb's max_tension";
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, BagWithCommandsAndMocapTipsFitsTheMountAndWritesItsUrdf) {
  const std::string dir = temporaryDirectory();
  const LimbFile truth = stiffer();
  const Eigen::Isometry3d mount = hangingMount();
  writeBag(dir + "/run.bag", measure(truth, 24, 3), false, mount, "world");
  const kt_common::ProcessResult run = calibrate("--bag '" + dir +
                                      "/run.bag' --tension-topic /kt/tendon_command --tip-topic "
                                      "/kt/mocap/tip --settle 0.5 --fit youngs_modulus,mount --urdf-out '" +
                                      dir + "/mount.urdf' --out '" + dir + "/limb.yaml'");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("24 tension and 960 tip messages (frame 'world'), 24 holds, 24 samples"), std::string::npos)
      << run.err;
  EXPECT_NE(run.out.find("mount (world -> limb_base): <origin xyz="), std::string::npos) << run.out;
  const limb_sim::LimbDescription urdf =
      limb_sim::parseLimbDescription(kt_common::readWholeFile(dir + "/mount.urdf"), "world", "limb_base", "limb_tip");
  EXPECT_LT((urdf.world_T_base.translation() - mount.translation()).norm(), 1e-5);
  EXPECT_LT(Eigen::AngleAxisd(urdf.world_T_base.linear().transpose() * mount.linear()).angle(), 1e-5);
  EXPECT_NEAR(urdf.nominalLength(), truth.model.geometry.length, 1e-12);
  EXPECT_NEAR(readLimbFile(dir + "/limb.yaml").model.material.youngs_modulus, truth.model.material.youngs_modulus, 1.0);

  // Without the settle time the moving tips are averaged in: the fit is off by millimetres.
  const kt_common::ProcessResult unsettled = calibrate("--bag '" + dir + "/run.bag' --settle 0 --fit youngs_modulus,mount");
  ASSERT_EQ(unsettled.status, 0) << unsettled.err;
  EXPECT_EQ(unsettled.out.find("tip error after:  mean 0.000 mm"), std::string::npos) << unsettled.out;

  // A topic that is not in the bag, or of another type: refused with what the bag has.
  const kt_common::ProcessResult missing = calibrate("--bag '" + dir + "/run.bag' --tip-topic /kt/limb_state --fit mount");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no messages on /kt/limb_state; the bag has /kt/tendon_command (kt_msgs/TendonForces)"),
            std::string::npos)
      << missing.err;
  const kt_common::ProcessResult wrong =
      calibrate("--bag '" + dir + "/run.bag' --tension-topic /kt/mocap/tip --fit youngs_modulus,mount");
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.err.find("has type geometry_msgs/PoseStamped"), std::string::npos) << wrong.err;
  std::ofstream(dir + "/not.bag") << "not a bag";
  EXPECT_EQ(calibrate("--bag '" + dir + "/not.bag' --fit mount").status, 2);
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, BagWithMeasuredTensionsAndLimbStates) {
  const std::string dir = temporaryDirectory();
  const LimbFile truth = stiffer();
  writeBag(dir + "/run.bag", measure(truth, 24, 4), true, Eigen::Isometry3d::Identity(), "limb_base");
  const kt_common::ProcessResult run = calibrate("--bag '" + dir +
                                      "/run.bag' --tension-topic /kt/tendon_states --tip-topic /kt/limb_state "
                                      "--fit youngs_modulus --out '" +
                                      dir + "/limb.yaml'");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("960 tension and 960 tip messages (frame 'limb_base'), 24 holds, 24 samples"),
            std::string::npos)
      << run.err;
  // The mean measured tension of a hold is the commanded one (the load-cell noise averages out).
  EXPECT_NEAR(readLimbFile(dir + "/limb.yaml").model.material.youngs_modulus, truth.model.material.youngs_modulus,
              0.001 * truth.model.material.youngs_modulus);

  // A mount from limb_base to limb_base is no URDF: refused before any file is written, with the way out.
  const std::string base = "--bag '" + dir +
                           "/run.bag' --tension-topic /kt/tendon_states --tip-topic /kt/limb_state "
                           "--fit youngs_modulus,mount --urdf-out '" +
                           dir + "/mount.urdf' --out '" + dir + "/mounted.yaml'";
  const kt_common::ProcessResult self = calibrate(base);
  EXPECT_EQ(self.status, 2);
  EXPECT_NE(self.err.find("name it with --mount-frame"), std::string::npos) << self.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/mounted.yaml"));
  EXPECT_EQ(calibrate(base + " --mount-frame world").status, 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/mount.urdf"));
  std::filesystem::remove_all(dir);
}

// Holds in time order from rest: each tendon pulled to 2, 4, 6 N and released to 4, 2, 0 N.
std::vector<Tensions> pullReleaseCycles() {
  std::vector<Tensions> holds;
  for (int i = 0; i < kTendonCount; ++i) {
    for (double t : {2.0, 4.0, 6.0, 4.0, 2.0, 0.0}) {
      Tensions hold = Tensions::Zero();
      hold(i) = t;
      holds.push_back(hold);
    }
  }
  return holds;
}

// The noise-free tips of `truth` through `holds` in order, the friction state carried by one solver.
std::vector<Measurement> measureHistory(const LimbFile& truth, const std::vector<Tensions>& holds) {
  const auto solver = makeForwardSolver(truth.model, truth.solver, truth.solver_kind);
  std::vector<Measurement> measurements;
  for (const Tensions& t : holds) {
    const RodSolution solution = solver->solve(t);
    EXPECT_TRUE(solution.converged);
    measurements.push_back({t, solution.tipPosition()});
  }
  return measurements;
}

LimbFile frictionTruth() {
  LimbFile truth = stiffer();
  truth.model.tendon_friction = 0.2;
  return truth;
}

TEST(CalibrateCli, FitsTendonFrictionFromACsvInTimeOrderAndRefusesOneWithoutReleases) {
  const std::string dir = temporaryDirectory();
  const LimbFile truth = frictionTruth();
  const std::string csv = writeCsv(dir + "/cycles.csv", measureHistory(truth, pullReleaseCycles()));
  const std::string fit = "--fit youngs_modulus,tendon_friction --out '" + dir + "/fitted.yaml' --force";
  const kt_common::ProcessResult run = calibrate("--csv '" + csv + "' " + fit);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("the lines are replayed in time order from rest"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("tendon_friction             0.2 +- "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("tip error after:  mean 0.000 mm"), std::string::npos) << run.out;
  const LimbFile fitted = readLimbFile(dir + "/fitted.yaml");
  EXPECT_NEAR(fitted.model.tendon_friction, 0.2, 1e-5);
  EXPECT_NEAR(fitted.model.material.youngs_modulus, truth.model.material.youngs_modulus, 1.0);

  // Only rising tensions: refused with what to record; the good recording then gets the same limb again.
  std::vector<Tensions> rising;
  for (int k = 1; k <= 12; ++k) rising.push_back(Tensions(0.5 * k, 0.25 * k, 0, 0));
  const std::string monotone = writeCsv(dir + "/rising.csv", measureHistory(truth, rising));
  const kt_common::ProcessResult refused = calibrate("--csv '" + monotone + "' " + fit);
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("refused: the data cannot determine tendon_friction: no tendon is released"),
            std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("pulled up and released again"), std::string::npos) << refused.err;
  const std::string first = kt_common::readWholeFile(dir + "/fitted.yaml");
  ASSERT_EQ(calibrate("--csv '" + csv + "' " + fit).status, 0);
  EXPECT_EQ(kt_common::readWholeFile(dir + "/fitted.yaml"), first);

  // A robust loss needs one residual block per sample, which the replay is not.
  const kt_common::ProcessResult robust = calibrate("--csv '" + csv + "' --fit tendon_friction --loss huber:0.002");
  EXPECT_EQ(robust.status, 2);
  EXPECT_NE(robust.err.find("robust loss is not available with tendon friction"), std::string::npos) << robust.err;
  std::filesystem::remove_all(dir);
}

TEST(CalibrateCli, BagWithFrictionReplaysItsUnsettledHolds) {
  // Holds of 2 s, and one of 0.3 s (shorter than the settle time): a pull of tendon 2 to 6 N between two holds at
  // 2 N, which makes the second one a release. It gives no sample but the limb went through it.
  const std::string dir = temporaryDirectory();
  const LimbFile truth = frictionTruth();
  std::vector<Tensions> holds = pullReleaseCycles();
  for (double t2 : {2.0, 6.0, 2.0}) holds.push_back(Tensions(1.0, t2, 0, 0));
  const std::vector<Measurement> measurements = measureHistory(truth, holds);
  const std::size_t spike = holds.size() - 2;
  {
    rosbag::Bag bag(dir + "/run.bag", rosbag::bagmode::Write);
    double start = 1.0;
    for (std::size_t k = 0; k < measurements.size(); ++k) {
      kt_msgs::TendonForces command;
      for (int i = 0; i < kTendonCount; ++i) command.tension[static_cast<std::size_t>(i)] = measurements[k].tensions(i);
      bag.write("/kt/tendon_command", ros::Time(start), command);
      const double hold = k == spike ? 0.3 : 2.0;
      for (double t = start + 0.01; t < start + hold; t += 0.05) {
        geometry_msgs::PoseStamped pose;
        pose.header.frame_id = "limb_base";
        pose.pose.position.x = measurements[k].tip.x();
        pose.pose.position.y = measurements[k].tip.y();
        pose.pose.position.z = measurements[k].tip.z();
        pose.pose.orientation.w = 1.0;
        bag.write("/kt/mocap/tip", ros::Time(t), pose);
      }
      start += hold;
    }
  }
  LimbFile start = truth;  // E known, mu fitted from 0
  start.model.tendon_friction = 0.0;
  std::ofstream(dir + "/start.yaml") << toLimbYaml(start);
  const kt_common::ProcessResult run = calibrate("--bag '" + dir + "/run.bag' --fit tendon_friction --limb '" + dir +
                                      "/start.yaml' --out '" + dir + "/fitted.yaml'");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("27 holds, 26 samples (1 holds without 3 tips after 0.5 s)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("26 samples and 1 unsettled holds replayed as commands"), std::string::npos) << run.err;
  EXPECT_NE(run.out.find("tip error after:  mean 0.000 mm"), std::string::npos) << run.out;
  EXPECT_NEAR(readLimbFile(dir + "/fitted.yaml").model.tendon_friction, 0.2, 1e-5);
  std::filesystem::remove_all(dir);
}

// Crafted JointState bags, each a clean bag with one length prefix changed: an effort[] of 2^29 + 1 doubles (roscpp
// allocated 4 GiB for it, then fitted E = 90059 Pa from the misread message, exit 0) and a name[] of 20 M strings
// (refused only after 643 MB). Both are refused before anything is allocated, naming topic, message and field, under
// a 2 GiB address-space limit and with a peak resident set below 200 MB; the clean bag then fits E = 87500 Pa.
TEST(CalibrateCli, CraftedBagLengthsAreRefusedInBoundedMemory) {
  const std::string dir = temporaryDirectory();
  const LimbFile truth = stiffer();
  writeBag(dir + "/run.bag", measure(truth, 24, 4), true, Eigen::Isometry3d::Identity(), "limb_base");
  const std::string args =
      " --tension-topic /kt/tendon_states --tip-topic /kt/limb_state --fit youngs_modulus --out '" + dir +
      "/limb.yaml'";
  // The first message's names (tendon3 first), its empty position[] and velocity[], its four efforts.
  const std::string efforts = "tendon4" + kt_common::uint32Bytes(0) + kt_common::uint32Bytes(0) + kt_common::uint32Bytes(4);
  const std::string names = kt_common::uint32Bytes(4) + kt_common::uint32Bytes(7) + "tendon3";
  const struct {
    std::string from, to, error;
  } cases[] = {
      {efforts, efforts.substr(0, 15) + kt_common::uint32Bytes((1u << 29) + 1),
       "/kt/tendon_states message 1: effort[] has 536870913 elements; at most 1024 are read"},
      {names, kt_common::uint32Bytes(20000000) + names.substr(4),
       "/kt/tendon_states message 1: name[] has 20000000 elements; at most 1024 are read"},
  };
  for (const auto& c : cases) {
    kt_common::writePatchedCopy(dir + "/run.bag", dir + "/crafted.bag", c.from, c.to);
    const kt_common::ProcessResult run = kt_common::runProcess(
        std::string("ulimit -v 2097152; '") + KT_CALIBRATE_BINARY + "' --bag '" + dir + "/crafted.bag'" + args, "");
    EXPECT_EQ(run.status, 2) << run.err;
    EXPECT_NE(run.err.find(dir + "/crafted.bag: " + c.error), std::string::npos) << run.err;
    EXPECT_LT(run.peak_rss_kb, 200 * 1024) << c.error;
    EXPECT_FALSE(std::filesystem::exists(dir + "/limb.yaml"));
  }
  const kt_common::ProcessResult clean = calibrate("--bag '" + dir + "/run.bag'" + args);
  ASSERT_EQ(clean.status, 0) << clean.err;
  EXPECT_EQ(truth.model.material.youngs_modulus, 87500.0);
  EXPECT_NEAR(readLimbFile(dir + "/limb.yaml").model.material.youngs_modulus, 87500.0, 0.001 * 87500.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cli
}  // namespace kt_cosserat_sim
