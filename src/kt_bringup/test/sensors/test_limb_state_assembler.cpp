// LimbStateAssembler without ROS: the tendons by name (any order, extra joints, missing / duplicate names), bad
// input (NaN, negative tension, bad quaternion, no stamp, a tip or a tension beyond its bound), stamps (stale, future,
// out of order), the tip offset in the marker's frame, the pair's interval and age and its stamp, the health report,
// and that one bad message never keeps the good ones after it from being used.
#include "limb_state_assembler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace kt_bringup::sensors;

namespace {

constexpr std::int64_t kSecond = 1000000000;
constexpr std::int64_t kStart = 1000 * kSecond;  // the clock at the first message
const double kNan = std::numeric_limits<double>::quiet_NaN();

MarkerPose marker(const Eigen::Vector3d& p, std::int64_t stamp) {
  MarkerPose m;
  m.position = p;
  m.stamp_ns = stamp;
  return m;
}

TensionSample tensions(const Eigen::Vector4d& t, std::int64_t stamp) {
  TensionSample s;
  s.tension = t;
  s.stamp_ns = stamp;
  return s;
}

bool contains(const std::optional<Problem>& p, const std::string& text) {
  return p && p->reason.find(text) != std::string::npos;
}

}  // namespace

TEST(TensionsFromJointState, TendonsByNameInAnyOrderOtherJointsIgnored) {
  const std::array<std::string, 4> names = {"t1", "t2", "t3", "t4"};
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  EXPECT_FALSE(tensionsFromJointState({"wrist", "t3", "t1", "t4", "t2"}, {9.0, 3.0, 1.0, 4.0, 2.0}, names, T));
  EXPECT_EQ(T, Eigen::Vector4d(1, 2, 3, 4));
}

TEST(TensionsFromJointState, MissingOrDuplicateNamesAndShortEffortAreMalformed) {
  const std::array<std::string, 4> names = {"tendon1", "tendon2", "tendon3", "tendon4"};
  Eigen::Vector4d T;
  const auto missing = tensionsFromJointState({"tendon1", "tendon2", "tendon3"}, {1, 2, 3}, names, T);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->severity, Severity::kError);
  EXPECT_NE(missing->reason.find("tendon 4 ('tendon4') nowhere"), std::string::npos) << missing->reason;
  EXPECT_TRUE(contains(
      tensionsFromJointState({"tendon1", "tendon2", "tendon3", "tendon4", "tendon2"}, {1, 2, 3, 4, 5}, names, T),
      "2 times"));
  EXPECT_TRUE(contains(tensionsFromJointState({"tendon1", "tendon2", "tendon3", "tendon4"}, {}, names, T),
                       "4 names but 0 efforts"));
  EXPECT_TRUE(contains(tensionsFromJointState({}, {}, names, T), "names: none"));
}

TEST(LimbStateAssembler, TipIsTheMarkerPlusTheOffsetInTheMarkersFrame) {
  AssemblerOptions o;
  o.tip_offset = Eigen::Vector3d(0.01, 0.0, 0.0);  // the tip 10 mm along the marker's x
  LimbStateAssembler a(o);
  MarkerPose m = marker(Eigen::Vector3d(0.3, 0.1, 0.2), kStart);
  m.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // x -> y
  TipSample tip;
  ASSERT_FALSE(a.checkMarker(m, kStart, tip));
  EXPECT_NEAR((tip.tip - Eigen::Vector3d(0.3, 0.11, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_EQ(tip.stamp_ns, kStart);
  EXPECT_TRUE(tip.orientation.isApprox(m.orientation));
}

TEST(LimbStateAssembler, PairWithinTheIntervalIsAStateStampedWithTheOlderStamp) {
  LimbStateAssembler a(AssemblerOptions{});  // max_interval 10 ms, max_age 0.25 s
  TipSample tip;
  ASSERT_FALSE(a.checkMarker(marker(Eigen::Vector3d(0.5, 0.0, 0.1), kStart + 5000000), kStart + 30000000, tip));
  const TensionSample t = tensions(Eigen::Vector4d(1, 2, 3, 4), kStart);
  ASSERT_FALSE(a.checkTensions(t, kStart + 30000000));
  AssembledState state;
  ASSERT_FALSE(a.assemble(tip, t, kStart + 30000000, state));
  EXPECT_EQ(state.stamp_ns, kStart);
  EXPECT_EQ(state.tension, Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(state.tip.tip, Eigen::Vector3d(0.5, 0.0, 0.1));
}

TEST(LimbStateAssembler, PairTooFarApartOrStaleIsNotPublished) {
  LimbStateAssembler a(AssemblerOptions{});
  TipSample tip;
  tip.stamp_ns = kStart + 20000000;  // 20 ms after the tensions
  AssembledState state;
  const auto apart = a.assemble(tip, tensions(Eigen::Vector4d::Ones(), kStart), kStart + 20000000, state);
  EXPECT_TRUE(contains(apart, "apart")) << (apart ? apart->reason : "");
  EXPECT_EQ(apart->severity, Severity::kWarn);
  tip.stamp_ns = kStart;
  EXPECT_TRUE(contains(a.assemble(tip, tensions(Eigen::Vector4d::Ones(), kStart), kStart + kSecond, state), "stale"));
  EXPECT_EQ(a.report(kStart + kSecond).published, 0u);
}

TEST(LimbStateAssembler, BadValuesAreMalformed) {
  LimbStateAssembler a(AssemblerOptions{});
  TipSample tip;
  EXPECT_TRUE(contains(a.checkMarker(marker(Eigen::Vector3d(kNan, 0, 0), kStart), kStart, tip), "not finite"));
  MarkerPose zero_q = marker(Eigen::Vector3d(0.1, 0, 0), kStart);
  zero_q.orientation.coeffs().setZero();
  EXPECT_TRUE(contains(a.checkMarker(zero_q, kStart, tip), "unit quaternion"));
  EXPECT_TRUE(contains(a.checkMarker(marker(Eigen::Vector3d(0.1, 0, 0), 0), kStart, tip), "no stamp"));
  EXPECT_TRUE(contains(a.checkTensions(tensions(Eigen::Vector4d(1, kNan, 0, 0), kStart), kStart), "tendon 2"));
  const auto negative = a.checkTensions(tensions(Eigen::Vector4d(1, 0, -0.5, 0), kStart), kStart);
  EXPECT_TRUE(contains(negative, "tendon 3 is negative")) << (negative ? negative->reason : "");
  EXPECT_EQ(negative->severity, Severity::kError);
}

TEST(LimbStateAssembler, ImplausibleTipsAndTensionsAreMalformedAndTheNextGoodPairIsAssembled) {
  LimbStateAssembler a(AssemblerOptions{});  // max_tip_distance 1.2 m, max_tension 20 N
  TipSample tip;
  // Finite, but no limb's: 1e300 m overflows the plain norm, which must not let it through either.
  const auto far = a.checkMarker(marker(Eigen::Vector3d(1e300, 0, 0), kStart), kStart, tip);
  EXPECT_TRUE(contains(far, "the tip is 1e+300 m from the origin of limb_base, beyond max_tip_distance = 1.2 m"))
      << (far ? far->reason : "accepted");
  EXPECT_EQ(far->severity, Severity::kError);
  EXPECT_TRUE(contains(a.checkMarker(marker(Eigen::Vector3d(0.0, 1.0, 0.7), kStart), kStart, tip), "1.2"));
  const auto huge = a.checkTensions(tensions(Eigen::Vector4d(1, 1e300, 0, 0), kStart), kStart);
  EXPECT_TRUE(contains(huge, "the tension of tendon 2 is 1e+300 N, above max_tension = 20 N"))
      << (huge ? huge->reason : "accepted");
  EXPECT_EQ(huge->severity, Severity::kError);
  EXPECT_TRUE(a.checkTensions(tensions(Eigen::Vector4d(0, 0, 0, 20.000000000000004), kStart), kStart));
  // Rejected messages leave no stamp behind: the good ones with the same stamps pair as usual.
  ASSERT_FALSE(a.checkMarker(marker(Eigen::Vector3d(0.5, 0.0, 0.1), kStart), kStart, tip));
  const TensionSample t = tensions(Eigen::Vector4d(1, 2, 3, 20), kStart);
  ASSERT_FALSE(a.checkTensions(t, kStart));
  AssembledState state;
  ASSERT_FALSE(a.assemble(tip, t, kStart, state));
  EXPECT_EQ(state.tip.tip, Eigen::Vector3d(0.5, 0.0, 0.1));
  EXPECT_EQ(state.tension, Eigen::Vector4d(1, 2, 3, 20));
  const Health h = a.report(kStart);
  EXPECT_EQ(h.malformed, 4u);
  EXPECT_EQ(h.published, 1u);
}

TEST(LimbStateAssembler, TheBoundsFollowTheOptions) {
  AssemblerOptions o;
  o.max_tip_distance = 2.5;  // a longer limb
  o.max_tension = 50.0;
  o.tip_offset = Eigen::Vector3d(0.0, 0.0, 0.5);  // the bound applies to the tip, not the marker
  LimbStateAssembler a(o);
  TipSample tip;
  EXPECT_FALSE(a.checkMarker(marker(Eigen::Vector3d(2.0, 0, 0), kStart), kStart, tip));
  EXPECT_TRUE(contains(a.checkMarker(marker(Eigen::Vector3d(0, 0, 2.2), kStart + 1), kStart, tip), "2.7 m"));
  EXPECT_FALSE(a.checkTensions(tensions(Eigen::Vector4d(50, 0, 0, 0), kStart), kStart));
  EXPECT_TRUE(contains(a.checkTensions(tensions(Eigen::Vector4d(50.5, 0, 0, 0), kStart + 1), kStart), "50 N"));
}

TEST(LimbStateAssembler, StaleFutureAndOutOfOrderStampsAreTimingProblems) {
  LimbStateAssembler a(AssemblerOptions{});
  const Eigen::Vector4d T = Eigen::Vector4d::Ones();
  const auto stale = a.checkTensions(tensions(T, kStart), kStart + kSecond);
  EXPECT_TRUE(contains(stale, "stale"));
  EXPECT_EQ(stale->severity, Severity::kWarn);
  EXPECT_TRUE(contains(a.checkTensions(tensions(T, kStart + 10 * kSecond), kStart), "future"));
  ASSERT_FALSE(a.checkTensions(tensions(T, kStart), kStart));
  EXPECT_TRUE(contains(a.checkTensions(tensions(T, kStart), kStart), "out of order"));
  EXPECT_TRUE(contains(a.checkTensions(tensions(T, kStart - 1000), kStart), "out of order"));
  EXPECT_FALSE(a.checkTensions(tensions(T, kStart + 1000), kStart));
}

TEST(LimbStateAssembler, ABadMessageDoesNotDegradeTheGoodOnesAfterIt) {
  LimbStateAssembler a(AssemblerOptions{});
  TipSample tip;
  // A future stamp is refused and not remembered: the next, correct stamps are in order.
  EXPECT_TRUE(a.checkMarker(marker(Eigen::Vector3d(0.1, 0, 0), kStart + 100 * kSecond), kStart, tip));
  EXPECT_TRUE(a.checkMarker(marker(Eigen::Vector3d(kNan, 0, 0), kStart), kStart, tip));
  EXPECT_TRUE(a.checkTensions(tensions(Eigen::Vector4d(-1, 0, 0, 0), kStart + 100 * kSecond), kStart));
  ASSERT_FALSE(a.checkMarker(marker(Eigen::Vector3d(0.1, 0, 0), kStart), kStart, tip));
  const TensionSample t = tensions(Eigen::Vector4d(1, 0, 0, 0), kStart);
  ASSERT_FALSE(a.checkTensions(t, kStart));
  AssembledState state;
  EXPECT_FALSE(a.assemble(tip, t, kStart, state));
}

TEST(LimbStateAssembler, HealthReportsMissingInputsProblemsAndStaleness) {
  LimbStateAssembler a(AssemblerOptions{});
  Health h = a.report(kStart);
  EXPECT_EQ(h.level, Severity::kWarn);
  EXPECT_NE(h.message.find("no limb state published yet (tip: none accepted yet; tensions: none accepted yet)"),
            std::string::npos)
      << h.message;

  TipSample tip;
  ASSERT_FALSE(a.checkMarker(marker(Eigen::Vector3d(0.1, 0, 0), kStart), kStart, tip));
  const TensionSample t = tensions(Eigen::Vector4d(1, 0, 0, 0), kStart);
  ASSERT_FALSE(a.checkTensions(t, kStart));
  AssembledState state;
  ASSERT_FALSE(a.assemble(tip, t, kStart, state));
  h = a.report(kStart + 100000000);
  EXPECT_EQ(h.level, Severity::kOk) << h.message;
  EXPECT_EQ(h.message, "publishing");
  EXPECT_EQ(h.published, 1u);

  a.record(Problem{Severity::kError, "no transform from 'camera'"});
  h = a.report(kStart + 100000000);
  EXPECT_EQ(h.level, Severity::kError);
  EXPECT_NE(h.message.find("1 malformed message(s) rejected (last: no transform from 'camera')"), std::string::npos)
      << h.message;
  EXPECT_EQ(a.report(kStart + 100000000).level, Severity::kOk) << "reported once, then the state flows again";

  h = a.report(kStart + kSecond);  // nothing for 1 s, more than max_age
  EXPECT_EQ(h.level, Severity::kWarn);
  EXPECT_NE(h.message.find("no limb state published for 1 s (tip: last accepted 1 s ago"), std::string::npos)
      << h.message;
  EXPECT_TRUE(a.staleness(kStart + kSecond));
  EXPECT_FALSE(a.staleness(kStart + 100000000));
}

TEST(LimbStateAssembler, OptionsAreValidated) {
  auto problem = [](auto change) {
    AssemblerOptions o;
    change(o);
    const auto p = validate(o);
    return p ? *p : std::string();
  };
  EXPECT_TRUE(problem([](AssemblerOptions&) {}).empty());
  EXPECT_NE(problem([](AssemblerOptions& o) { o.base_frame = "/limb_base"; }).find("base_frame"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.tip_offset.x() = kNan; }).find("tip_offset"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_interval = 0.0; }).find("max_interval"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_age = -1.0; }).find("max_age"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.tendon_names[2] = "tendon1"; }).find("two tendons"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.tendon_names[3] = ""; }).find("tendon_names[3]"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_tip_distance = kNan; }).find("max_tip_distance = nan m"),
            std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_tip_distance = 1e300; }).find("max_tip_distance"),
            std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_tension = 0.0; }).find("max_tension = 0 N"), std::string::npos);
  EXPECT_NE(problem([](AssemblerOptions& o) { o.max_tension = 1e300; }).find("max_tension"), std::string::npos);
  AssemblerOptions bad;
  bad.max_age = kNan;
  EXPECT_THROW(LimbStateAssembler{bad}, std::invalid_argument);
}
