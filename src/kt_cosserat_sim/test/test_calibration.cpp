// The calibration core: the CSV reader, the quasi-static pairing, the fit (parameters recovered from synthetic
// measurements, the mount, a robust loss against outliers, tendon friction from holds in time order) and every
// refusal.
#include "kt_cosserat_sim/calibration.hpp"
#include "kt_cosserat_sim/calibration_samples.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

namespace kt_cosserat_sim {
namespace calibration {
namespace {

std::vector<Sample> parse(const std::string& text) {
  std::istringstream in(text);
  return readSamplesCsv(in, "test.csv");
}

std::string csvError(const std::string& text) {
  try {
    parse(text);
  } catch (const SampleError& e) {
    return e.what();
  }
  return "";
}

// Measurements of `truth`: tensions uniform in [0, max_tension], the tip moved by `mount` plus Gaussian noise of
// `sigma` per axis. Deterministic for a seed.
std::vector<Sample> simulate(const LimbFile& truth, int count, double max_tension, double sigma, unsigned seed,
                             const Eigen::Isometry3d& mount = Eigen::Isometry3d::Identity()) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> tension(0.0, max_tension);
  std::normal_distribution<double> noise(0.0, sigma);
  const auto solver = makeForwardSolver(truth.model, truth.solver, truth.solver_kind);
  std::vector<Sample> samples;
  for (int k = 0; k < count; ++k) {
    Sample s;
    for (int i = 0; i < kTendonCount; ++i) s.tensions(i) = tension(random);
    solver->resetWarmStart();
    const RodSolution solution = solver->solve(s.tensions);
    EXPECT_TRUE(solution.converged) << solution.message;
    s.tip = mount * solution.tipPosition() + Eigen::Vector3d(noise(random), noise(random), noise(random));
    s.where = "sample " + std::to_string(k);
    samples.push_back(s);
  }
  return samples;
}

// The calibration target's limb (calibration.md): Young's modulus x1.25 and both tendon offsets +10 %.
LimbFile stiffer() {
  LimbFile truth;
  truth.model.material.youngs_modulus *= 1.25;
  truth.model.geometry.tendon_offset_base *= 1.1;
  truth.model.geometry.tendon_offset_tip *= 1.1;
  return truth;
}

CalibrationOptions fitOf(const std::string& list) {
  CalibrationOptions options;
  options.fit = parseFitList(list);
  return options;
}

std::string refusal(const LimbFile& start, const std::vector<Sample>& samples, const CalibrationOptions& options) {
  try {
    calibrate(start, samples, options);
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

const FittedValue& valueOf(const CalibrationResult& result, const std::string& key) {
  for (const FittedValue& v : result.values) {
    if (v.key == key) return v;
  }
  throw std::out_of_range(key);
}

TEST(CalibrationCsv, ReadsBlankAndCommaSeparatedLinesWithHeaderAndComments) {
  const auto samples = parse(
      "T1,T2,T3,T4,x,y,z\n# a comment\n\n1,2,3,4,0.5,0.1,-0.1\n1 2 3 4 0.5 0.1 -0.1 # c\n"
      "1, 2 ,3,\t4,0.5 , 0.1,-0.1\r\n");
  ASSERT_EQ(samples.size(), 3u);
  for (const Sample& s : samples) {
    EXPECT_EQ(s.tensions, Tensions(1, 2, 3, 4));
    EXPECT_EQ(s.tip, Eigen::Vector3d(0.5, 0.1, -0.1));
  }
  EXPECT_EQ(samples[0].where, "test.csv:4");
  EXPECT_EQ(samples[2].where, "test.csv:6");
}

TEST(CalibrationCsv, RefusesMalformedLinesNonFiniteValuesAndEmptyFiles) {
  EXPECT_NE(csvError("1 2 3 4 0.5 0.1\n").find("test.csv:1: 6 fields, expected 7"), std::string::npos);
  EXPECT_NE(csvError("1 2 3 4 0.5 0.1 0 0\n").find("8 fields"), std::string::npos);
  EXPECT_NE(csvError("1,,3,4,0.5,0.1,0\n").find("T2 '' is not a finite number"), std::string::npos) << "an empty field";
  EXPECT_NE(csvError("1,2,3,4,0.5,0.1,0,\n").find("8 fields"), std::string::npos) << "a trailing comma";
  EXPECT_NE(csvError("1 2 3 4 0.5 0.1 0\n1 2 nan 4 0.5 0.1 0\n").find("test.csv:2: T3 'nan' is not a finite number"),
            std::string::npos);
  EXPECT_NE(csvError("1 2 3 4 0.5 inf 0\n").find("y 'inf'"), std::string::npos);
  EXPECT_NE(csvError("1 2 3 4 0.5 1e999 0\n").find("y '1e999'"), std::string::npos);
  // A mistyped number on the first line is an error, not a header.
  EXPECT_NE(csvError("1 2 3 4x 0.5 0.1 0\n").find("T4 '4x'"), std::string::npos);
  // Bounded memory: a line without end, more samples than a fit can take.
  EXPECT_NE(csvError("1 2 3 4 0.5 0.1 0\n" + std::string(5000, ' ')).find("test.csv:2: a line longer than 4096"),
            std::string::npos);
  std::string many;
  for (std::size_t k = 0; k <= kMaxSamples; ++k) many += "1 2 3 4 0.5 0.1 0\n";
  EXPECT_NE(csvError(many).find("test.csv:100001: more than 100000 samples"), std::string::npos);
  EXPECT_NE(csvError("").find("no samples"), std::string::npos);
  EXPECT_NE(csvError("# only a comment\n\n").find("no samples"), std::string::npos);
  EXPECT_NE(csvError("T1 T2 T3 T4 x y z\n").find("no samples"), std::string::npos);
  EXPECT_NE(csvError("T1 T2 T3 T4 x y z\nT1 T2 T3 T4 x y z\n").find("test.csv:2: T1 'T1'"), std::string::npos)
      << "only the first line may be a header";
}

TEST(CalibrationPairing, AveragesTheSettledTipsOfEachHold) {
  const std::vector<TimedTensions> tensions = {{0.0, Tensions(1, 0, 0, 0)},
                                               {0.5, Tensions(1.004, 0, 0, 0)},
                                               {2.0, Tensions(0, 2, 0, 0)},
                                               {4.0, Tensions(0, 0, 3, 0)}};
  std::vector<TimedTip> tips;
  for (int k = 0; k < 80; ++k) {
    const double t = 0.1 * k;
    // Before 0.5 s after each change the tip is still moving (a value far from the settled one).
    const double settled = t < 2.0 ? 1.0 : t < 4.0 ? 2.0 : 3.0;
    const double since = t < 2.0 ? t : t < 4.0 ? t - 2.0 : t - 4.0;
    tips.push_back({t, Eigen::Vector3d(since < 0.5 ? 100.0 : settled, 0, 0)});
  }
  PairingOptions options;
  options.settle = 0.5;
  options.tolerance = 0.01;
  const Pairing pairing = pairQuasiStatic(tensions, tips, options);
  EXPECT_EQ(pairing.holds, 3);
  ASSERT_EQ(pairing.samples.size(), 3u);
  EXPECT_NEAR(pairing.samples[0].tensions(0), 1.002, 1e-12) << "the mean of the hold's two messages";
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(pairing.samples[static_cast<std::size_t>(k)].tip.x(), k + 1.0);
  EXPECT_NE(pairing.samples[1].where.find("t = 2 s"), std::string::npos) << pairing.samples[1].where;

  // A hold too short to settle gives no sample.
  options.settle = 2.5;
  const Pairing unsettled = pairQuasiStatic(tensions, tips, options);
  EXPECT_EQ(unsettled.holds_unsettled, 2);
  ASSERT_EQ(unsettled.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(unsettled.samples[0].tip.x(), 3.0) << "the last hold lasts to the end of the recording";
  // The sequence a fit with friction replays: every hold in time order, the unsettled ones as commands only.
  ASSERT_EQ(unsettled.sequence.size(), 3u);
  EXPECT_FALSE(unsettled.sequence[0].has_tip);
  EXPECT_NEAR(unsettled.sequence[0].tensions(0), 1.002, 1e-12);
  EXPECT_FALSE(unsettled.sequence[1].has_tip);
  EXPECT_EQ(unsettled.sequence[1].tensions, Tensions(0, 2, 0, 0));
  EXPECT_TRUE(unsettled.sequence[2].has_tip);
  EXPECT_DOUBLE_EQ(unsettled.sequence[2].tip.x(), 3.0);

  EXPECT_THROW(pairQuasiStatic({tensions[1], tensions[0]}, tips, PairingOptions{}), std::invalid_argument);
  PairingOptions bad;
  bad.settle = -1.0;
  EXPECT_THROW(pairQuasiStatic(tensions, tips, bad), std::invalid_argument);
}

TEST(CalibrationOptionsParsing, FitListsAndLosses) {
  EXPECT_EQ(parseFitList("youngs_modulus,mount"),
            (std::vector<Parameter>{Parameter::kYoungsModulus, Parameter::kMount}));
  EXPECT_EQ(scalarCount(parseFitList("density,mount")), 7);
  EXPECT_EQ(parseFitList("tendon_friction,youngs_modulus"),
            (std::vector<Parameter>{Parameter::kTendonFriction, Parameter::kYoungsModulus}));
  for (const char* bad : {"", "youngs", "density,density", "density,", ",density", "friction"}) {
    EXPECT_THROW(parseFitList(bad), std::invalid_argument) << bad;
  }
  EXPECT_EQ(parseLoss("squared").kind, LossKind::kSquared);
  const Loss huber = parseLoss("huber:0.002");
  EXPECT_EQ(huber.kind, LossKind::kHuber);
  EXPECT_DOUBLE_EQ(huber.scale, 0.002);
  EXPECT_EQ(parseLoss("cauchy:1e-3").kind, LossKind::kCauchy);
  for (const char* bad : {"huber", "huber:", "huber:0", "huber:-1", "cauchy:nan", "l1:0.1", "huber:1x"}) {
    EXPECT_THROW(parseLoss(bad), std::invalid_argument) << bad;
  }
}

TEST(CalibrationFit, RecoversYoungsModulusAndBothOffsets) {
  const LimbFile truth = stiffer();
  const std::vector<Sample> samples = simulate(truth, 60, 5.0, 0.0005 / std::sqrt(3.0), 1);
  std::vector<Progress> progress;
  CalibrationOptions options = fitOf("youngs_modulus,tendon_offset_base,tendon_offset_tip");
  options.progress = [&](const Progress& p) { progress.push_back(p); };
  const CalibrationResult r = calibrate(LimbFile{}, samples, options);
  const std::pair<const char*, double> expected[] = {
      {"material/youngs_modulus", truth.model.material.youngs_modulus},
      {"geometry/tendon_offset_base", truth.model.geometry.tendon_offset_base},
      {"geometry/tendon_offset_tip", truth.model.geometry.tendon_offset_tip}};
  for (const auto& [key, value] : expected) {
    const FittedValue& v = valueOf(r, key);
    EXPECT_NEAR(v.value, value, 0.02 * value) << key;
    // The truth within 4 standard errors, which are small but not zero.
    EXPECT_LT(std::abs(v.value - value), 4.0 * v.standard_error) << key << " +- " << v.standard_error;
    EXPECT_GT(v.standard_error, 0.0);
    EXPECT_LT(v.standard_error, 0.02 * value);
    EXPECT_FALSE(v.at_bound);
  }
  EXPECT_EQ(r.used.size(), 60u);
  EXPECT_GT(r.before.mean, 0.005) << "the nominal limb is millimetres off";
  EXPECT_LT(r.after.mean, 0.0007) << "the noise level (0.46 mm mean for 0.5 mm RMS)";
  EXPECT_LE(r.after.mean, r.after.p95);
  EXPECT_LE(r.after.p95, r.after.max);
  EXPECT_GE(r.reciprocal_condition, kMinReciprocalCondition);
  ASSERT_GE(progress.size(), 2u);
  EXPECT_NEAR(progress.front().mean_tip_error, r.before.mean, 1e-9) << "iteration 0 is the start";
  EXPECT_LT(progress.back().mean_tip_error, 0.0007);
  // The limb written is the start limb with the fitted values only.
  EXPECT_EQ(r.limb.model.material.density, LimbFile{}.model.material.density);
  EXPECT_EQ(r.limb.model.material.youngs_modulus, valueOf(r, "material/youngs_modulus").value);
}

TEST(CalibrationFit, RecoversTheMount) {
  // The hanging mount of urdf/limb.urdf (pitch pi/2), 1.5 m up and turned a little more, so that no axis is special.
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.1, -0.2, 1.5);
  mount.linear() =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  LimbFile truth;
  truth.model.material.youngs_modulus *= 1.25;
  const std::vector<Sample> samples = simulate(truth, 60, 5.0, 0.0002, 2, mount);
  CalibrationOptions options = fitOf("youngs_modulus,mount");
  const CalibrationResult r = calibrate(LimbFile{}, samples, options);
  ASSERT_TRUE(r.mount.has_value());
  EXPECT_LT((r.mount->translation() - mount.translation()).norm(), 0.001);
  EXPECT_LT(Eigen::AngleAxisd(r.mount->linear().transpose() * mount.linear()).angle(), 0.002);
  const double E = truth.model.material.youngs_modulus;
  EXPECT_NEAR(valueOf(r, "material/youngs_modulus").value, E, 0.01 * E);
  EXPECT_GT(r.before.mean, r.after.mean);
  EXPECT_EQ(valueOf(r, "mount/x").unit, "m");
  EXPECT_EQ(valueOf(r, "mount/rotation_z").unit, "rad");

  // Without the mount, tips in another frame are beyond reach: refused with a hint.
  EXPECT_NE(refusal(LimbFile{}, samples, fitOf("youngs_modulus")).find("fit the mount"), std::string::npos);
}

TEST(CalibrationFit, RobustLossResistsOutliers) {
  const LimbFile truth = stiffer();
  std::vector<Sample> samples = simulate(truth, 60, 5.0, 0.0003, 3);
  for (std::size_t k = 0; k < samples.size(); k += 10) samples[k].tip.y() += 0.03;  // 6 markers 30 mm off
  CalibrationOptions options = fitOf("youngs_modulus,tendon_offset_base,tendon_offset_tip");
  options.loss = parseLoss("cauchy:0.002");
  const CalibrationResult robust = calibrate(LimbFile{}, samples, options);
  const double E = truth.model.material.youngs_modulus;
  EXPECT_NEAR(valueOf(robust, "material/youngs_modulus").value, E, 0.03 * E);
  options.loss = Loss{};
  const CalibrationResult squared = calibrate(LimbFile{}, samples, options);
  EXPECT_GT(std::abs(valueOf(squared, "material/youngs_modulus").value - E),
            std::abs(valueOf(robust, "material/youngs_modulus").value - E));
}

TEST(CalibrationRefusals, TooFewSamplesAndInvalidValues) {
  const LimbFile nominal;
  const std::vector<Sample> samples = simulate(stiffer(), 12, 5.0, 0.0003, 4);
  const CalibrationOptions three = fitOf("youngs_modulus,tendon_offset_base,tendon_offset_tip");
  EXPECT_NE(refusal(nominal, std::vector<Sample>(samples.begin(), samples.begin() + 8), three)
                .find("too few samples: 8 for 3 unknowns (at least 3 per unknown, 9"),
            std::string::npos);
  EXPECT_NE(refusal(nominal, samples, fitOf("mount")).find("too few samples: 12 for 6 unknowns"), std::string::npos);

  const auto with = [&](const std::function<void(Sample&)>& change) {
    std::vector<Sample> changed = samples;
    change(changed[5]);
    return refusal(nominal, changed, three);
  };
  EXPECT_NE(with([](Sample& s) { s.tensions(1) = NAN; }).find("sample 5: tension of tendon 2 is not finite"),
            std::string::npos);
  EXPECT_NE(with([](Sample& s) { s.tensions(2) = -0.5; }).find("sample 5: tension of tendon 3 is negative"),
            std::string::npos);
  EXPECT_NE(with([](Sample& s) { s.tensions(3) = 10.5; }).find("sample 5: tension of tendon 4"), std::string::npos);
  EXPECT_NE(with([](Sample& s) { s.tip.z() = INFINITY; }).find("sample 5: the tip is not finite"), std::string::npos);
  EXPECT_NE(with([](Sample& s) { s.tip *= 1000.0; }).find("tips must be in metres"), std::string::npos);
}

TEST(CalibrationRefusals, SamplesTheStartLimbCannotSolve) {
  // The extensible law fails under strong co-contraction (1 + eps3 below its range): those samples are dropped
  // with a warning up to max_failed_fraction, refused above.
  LimbFile extensible;
  extensible.model.axial_law = AxialLaw::kExtensible;
  std::vector<Sample> samples = simulate(extensible, 20, 3.0, 0.0003, 5);
  samples[3].tensions = Tensions(10, 10, 10, 10);
  std::vector<std::string> warnings;
  CalibrationOptions options = fitOf("youngs_modulus");
  options.warning = [&](const std::string& w) { warnings.push_back(w); };
  options.max_failed_fraction = 0.05;
  const CalibrationResult r = calibrate(extensible, samples, options);
  EXPECT_EQ(r.dropped, std::vector<std::size_t>{3});
  EXPECT_EQ(r.used.size(), 19u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("sample 3: the start limb does not solve it"), std::string::npos) << warnings[0];

  samples[4].tensions = Tensions(10, 10, 10, 10);
  EXPECT_NE(refusal(extensible, samples, options).find("does not solve 2 of 20 samples"), std::string::npos);
}

TEST(CalibrationRefusals, ParametersTheDataDoNotDetermine) {
  // Without gravity the shape depends on T r(s) / (E I(s)) only (up to the tendons' own geometry): E and both
  // offsets scaled together move no tip.
  LimbFile weightless;
  weightless.model.environment.gravity = 0.0;
  const std::vector<Sample> samples = simulate(weightless, 30, 5.0, 0.0003, 6);
  const std::string scaling =
      refusal(weightless, samples, fitOf("youngs_modulus,tendon_offset_base,tendon_offset_tip"));
  EXPECT_NE(scaling.find("do not determine these parameters separately"), std::string::npos) << scaling;
  for (const char* name : {"youngs_modulus", "tendon_offset_base", "tendon_offset_tip"}) {
    EXPECT_NE(scaling.find(name), std::string::npos) << scaling;
  }
  // ... and the density changes nothing at all.
  EXPECT_NE(refusal(weightless, samples, fitOf("density")).find("the data do not determine density"),
            std::string::npos);
}

TEST(CalibrationRefusals, InvalidOptionsAndStartLimb) {
  const std::vector<Sample> samples = simulate(LimbFile{}, 12, 5.0, 0.0003, 7);
  CalibrationOptions options = fitOf("youngs_modulus");
  options.threads = 0;
  EXPECT_THROW(calibrate(LimbFile{}, samples, options), std::invalid_argument);
  LimbFile no_offset;
  no_offset.model.geometry.tendon_offset_tip = 0.0;
  EXPECT_NE(refusal(no_offset, samples, fitOf("tendon_offset_tip")).find("cannot be fitted"), std::string::npos);
}

// Holds in time order from rest: each tendon pulled up to `peak` and released to 0 N (three steps each way), then a
// random walk of all four tensions (N(0, 0.5 N) steps reflected into [0, peak]).
std::vector<Tensions> cyclesAndWalk(int walk_steps, double peak, unsigned seed) {
  std::vector<Tensions> holds;
  for (int i = 0; i < kTendonCount; ++i) {
    for (double share : {1.0 / 3, 2.0 / 3, 1.0, 2.0 / 3, 1.0 / 3, 0.0}) {
      Tensions t = Tensions::Zero();
      t(i) = share * peak;
      holds.push_back(t);
    }
  }
  std::mt19937_64 random(seed);
  std::normal_distribution<double> step(0.0, 0.5);
  Tensions t = Tensions::Zero();
  for (int k = 0; k < walk_steps; ++k) {
    for (int i = 0; i < kTendonCount; ++i) {
      t(i) = std::abs(t(i) + step(random));
      if (t(i) > peak) t(i) = 2.0 * peak - t(i);
    }
    holds.push_back(t);
  }
  return holds;
}

// The tips of `truth` commanded through `holds` in order by one solver (the friction state carried, as kt_forward
// does), plus Gaussian noise of `sigma` per axis.
std::vector<Sample> simulateHistory(const LimbFile& truth, const std::vector<Tensions>& holds, double sigma,
                                    unsigned seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const auto solver = makeForwardSolver(truth.model, truth.solver, truth.solver_kind);
  std::vector<Sample> samples;
  for (std::size_t k = 0; k < holds.size(); ++k) {
    const RodSolution solution = solver->solve(holds[k]);
    EXPECT_TRUE(solution.converged) << solution.message;
    Sample s;
    s.tensions = holds[k];
    s.tip = solution.tipPosition() + Eigen::Vector3d(noise(random), noise(random), noise(random));
    s.where = "hold " + std::to_string(k);
    samples.push_back(s);
  }
  return samples;
}

LimbFile frictionLimb(double mu, double youngs_scale) {
  LimbFile limb;
  limb.model.tendon_friction = mu;
  limb.model.material.youngs_modulus *= youngs_scale;
  return limb;
}

TEST(CalibrationFriction, RecoversFrictionFromHoldsWithReleases) {
  const LimbFile truth = frictionLimb(0.2, 1.0);
  const std::vector<Sample> samples = simulateHistory(truth, cyclesAndWalk(12, 6.0, 1), 0.0003, 11);
  const CalibrationResult r = calibrate(LimbFile{}, samples, fitOf("tendon_friction"));
  const FittedValue& mu = valueOf(r, "tendon_friction");
  EXPECT_EQ(mu.start, 0.0) << "the nominal limb is frictionless";
  EXPECT_NEAR(mu.value, 0.2, 0.01);
  EXPECT_GT(mu.standard_error, 0.0);
  EXPECT_LT(mu.standard_error, 0.01);
  EXPECT_LT(std::abs(mu.value - 0.2), 4.0 * mu.standard_error) << mu.value << " +- " << mu.standard_error;
  EXPECT_EQ(r.limb.model.tendon_friction, mu.value);
  EXPECT_EQ(r.used.size(), samples.size());
  EXPECT_GT(r.before.mean, 0.005) << "friction moves the tips by millimetres";
  EXPECT_LT(r.after.mean, 0.0006) << "the noise level (0.48 mm mean for 0.3 mm per axis)";
}

TEST(CalibrationFriction, FitsFrictionTogetherWithYoungsModulus) {
  const LimbFile truth = frictionLimb(0.2, 1.2);
  const std::vector<Sample> samples = simulateHistory(truth, cyclesAndWalk(16, 6.0, 2), 0.0005, 12);
  std::vector<Progress> progress;
  CalibrationOptions options = fitOf("youngs_modulus,tendon_friction");
  options.progress = [&](const Progress& p) { progress.push_back(p); };
  const CalibrationResult r = calibrate(LimbFile{}, samples, options);
  const std::pair<const char*, double> expected[] = {{"material/youngs_modulus", truth.model.material.youngs_modulus},
                                                     {"tendon_friction", 0.2}};
  for (const auto& [key, value] : expected) {
    const FittedValue& v = valueOf(r, key);
    EXPECT_NEAR(v.value, value, 0.05 * value) << key;
    EXPECT_LT(std::abs(v.value - value), 4.0 * v.standard_error) << key << " +- " << v.standard_error;
    EXPECT_GT(v.standard_error, 0.0) << key;
    EXPECT_FALSE(v.at_bound) << key;
  }
  EXPECT_GE(r.reciprocal_condition, kMinReciprocalCondition);
  EXPECT_LT(r.after.mean, 0.001) << "the noise level (0.8 mm mean for 0.5 mm per axis)";
  ASSERT_GE(progress.size(), 2u);
  EXPECT_NEAR(progress.front().mean_tip_error, r.before.mean, 1e-9) << "iteration 0 is the start";

  // The replays of a Jacobian on several threads give the same fit.
  options.threads = 3;
  const CalibrationResult threaded = calibrate(LimbFile{}, samples, options);
  for (std::size_t k = 0; k < r.values.size(); ++k) {
    EXPECT_EQ(threaded.values[k].value, r.values[k].value) << r.values[k].key;
    EXPECT_EQ(threaded.values[k].standard_error, r.values[k].standard_error) << r.values[k].key;
  }
}

TEST(CalibrationFriction, AStartLimbWithFrictionReplaysTheHistory) {
  // mu known (the start limb's) and E fitted: the holds are still replayed in time order. Independent solves of the
  // same tensions would miss the released tips by millimetres and bias E.
  const LimbFile truth = frictionLimb(0.2, 1.2);
  const std::vector<Sample> samples = simulateHistory(truth, cyclesAndWalk(8, 6.0, 3), 0.0, 0);
  const CalibrationResult r = calibrate(frictionLimb(0.2, 1.0), samples, fitOf("youngs_modulus"));
  EXPECT_NEAR(valueOf(r, "material/youngs_modulus").value, truth.model.material.youngs_modulus,
              1e-4 * truth.model.material.youngs_modulus);
  EXPECT_LT(r.after.max, 1e-5) << "noise-free tips are fitted exactly";
  EXPECT_EQ(r.limb.model.tendon_friction, 0.2);
}

TEST(CalibrationFriction, FrictionlessDataGiveMuZero) {
  const std::vector<Sample> samples = simulateHistory(LimbFile{}, cyclesAndWalk(8, 6.0, 4), 0.0003, 13);
  const CalibrationResult r = calibrate(LimbFile{}, samples, fitOf("tendon_friction"));
  EXPECT_LT(valueOf(r, "tendon_friction").value, 0.01) << "mu = 0 is a valid answer, at the lower bound";
}

TEST(CalibrationFriction, RefusesDataWithoutReleasesThenFitsGoodData) {
  const LimbFile truth = frictionLimb(0.2, 1.0);
  const std::vector<Sample> good = simulateHistory(truth, cyclesAndWalk(4, 6.0, 5), 0.0003, 14);
  const CalibrationResult first = calibrate(LimbFile{}, good, fitOf("tendon_friction"));

  // Every tension only rises (from rest up a staircase): no hysteresis to see.
  std::vector<Tensions> rising;
  for (int k = 1; k <= 20; ++k) rising.push_back(Tensions(0.3 * k, 0.1 * k, 0.2 * (k / 2), 0.0));
  const std::vector<Sample> monotone = simulateHistory(truth, rising, 0.0003, 15);
  const std::string refused = refusal(LimbFile{}, monotone, fitOf("youngs_modulus,tendon_friction"));
  EXPECT_NE(refused.find("cannot determine tendon_friction: no tendon is released"), std::string::npos) << refused;
  EXPECT_NE(refused.find("record the holds in time order from rest with tendons pulled up and released"),
            std::string::npos)
      << refused;
  // A drop below kMinFrictionRelease (a load cell's noise) is no release either.
  std::vector<Sample> jitter = monotone;
  jitter[10].tensions(0) = 2.95;  // 0.05 N below hold 9's 3 N
  EXPECT_NE(refusal(LimbFile{}, jitter, fitOf("tendon_friction")).find("no tendon is released"), std::string::npos);
  // Without tendon_friction in the fit the same data are fine (mu known from the start limb).
  EXPECT_NO_THROW(calibrate(frictionLimb(0.2, 1.0), monotone, fitOf("youngs_modulus")));

  // A robust loss needs a block per sample; the shooting solver has no friction.
  CalibrationOptions robust = fitOf("tendon_friction");
  robust.loss = parseLoss("huber:0.002");
  EXPECT_NE(refusal(LimbFile{}, good, robust).find("robust loss is not available with tendon friction"),
            std::string::npos);
  LimbFile shooting;
  shooting.solver_kind = SolverKind::kShooting;
  EXPECT_NE(refusal(shooting, good, fitOf("tendon_friction")).find("solver/method shooting"), std::string::npos);

  // After the refusals the good data get the same answer as before them.
  const CalibrationResult again = calibrate(LimbFile{}, good, fitOf("tendon_friction"));
  EXPECT_EQ(valueOf(again, "tendon_friction").value, valueOf(first, "tendon_friction").value);
  EXPECT_EQ(valueOf(again, "tendon_friction").standard_error, valueOf(first, "tendon_friction").standard_error);
  EXPECT_NEAR(valueOf(first, "tendon_friction").value, 0.2, 0.02);
}

TEST(CalibrationFriction, UnsettledHoldsAreReplayedAsCommands) {
  // A short pull of tendon 1 to 6 N between two settled holds at 2 N: the limb went through it, so the second 2 N
  // hold is a release. Replayed without it the fit could not match that tip.
  const LimbFile truth = frictionLimb(0.2, 1.0);
  std::vector<Tensions> holds = cyclesAndWalk(6, 6.0, 6);
  for (double t1 : {2.0, 6.0, 2.0}) holds.push_back(Tensions(t1, 0.5, 0, 0));
  std::vector<Sample> samples = simulateHistory(truth, holds, 0.0, 0);
  samples[samples.size() - 2].has_tip = false;
  samples[samples.size() - 2].tip = Eigen::Vector3d::Constant(NAN);  // not measured: never read
  const CalibrationResult r = calibrate(LimbFile{}, samples, fitOf("tendon_friction"));
  EXPECT_NEAR(valueOf(r, "tendon_friction").value, 0.2, 1e-4);
  EXPECT_LT(r.after.max, 1e-5);
  EXPECT_EQ(r.used.size(), samples.size() - 1);
  EXPECT_EQ(std::count(r.used.begin(), r.used.end(), samples.size() - 2), 0);

  samples.erase(samples.end() - 2);
  EXPECT_GT(calibrate(LimbFile{}, samples, fitOf("tendon_friction")).after.max, 0.001)
      << "without the short pull the last tip is not the limb's";
}

TEST(CalibrationUrdf, OriginRoundTripsIncludingTheHangingMount) {
  for (const Eigen::Vector3d& rpy :
       {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0, M_PI / 2, 0), Eigen::Vector3d(0, -M_PI / 2, 0.4),
        Eigen::Vector3d(-3, 0.1, 2), Eigen::Vector3d(0.3, M_PI / 2 - 1e-8, 0.2)}) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0.1, 0.2, 1.0);
    pose.linear() =
        (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const UrdfOrigin origin = toUrdfOrigin(pose);
    const Eigen::Matrix3d back = (Eigen::AngleAxisd(origin.rpy.z(), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(origin.rpy.y(), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(origin.rpy.x(), Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    EXPECT_TRUE(back.isApprox(pose.linear(), 1e-12)) << rpy.transpose();
    EXPECT_EQ(origin.xyz, pose.translation());
  }
  EXPECT_EQ(formatUrdfOrigin({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0.5, 0)}),
            "<origin xyz=\"0 0 1\" rpy=\"0 0.5 0\"/>");
}

}  // namespace
}  // namespace calibration
}  // namespace kt_cosserat_sim
