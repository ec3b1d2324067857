#include "limb_state_assembler.hpp"

#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace kt_bringup {
namespace sensors {
namespace {

using kt_cosserat_sim::shortestDecimal;

// Upper ends of the plausibility bounds' own range: beyond them a bound checks nothing.
constexpr double kMaxTipDistance = 100.0;  // m
constexpr double kMaxTension = 1e6;        // N

std::int64_t toNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

std::string seconds(std::int64_t ns) {
  std::ostringstream out;
  out.precision(3);
  out << static_cast<double>(ns) * 1e-9 << " s";
  return out.str();
}

Problem malformed(const std::string& reason) { return {Severity::kError, reason}; }
Problem timing(const std::string& reason) { return {Severity::kWarn, reason}; }

}  // namespace

std::optional<std::string> validate(const AssemblerOptions& o) {
  std::ostringstream out;
  if (o.base_frame.empty() || o.base_frame.front() == '/') {
    out << "base_frame = '" << o.base_frame << "' must be a non-empty tf2 frame id without a leading '/'";
  } else if (!o.tip_offset.allFinite() || o.tip_offset.norm() > 1.0) {
    out << "tip_offset must be finite and at most 1 m long";
  } else if (!(o.max_interval > 0.0) || !std::isfinite(o.max_interval)) {
    out << "max_interval = " << o.max_interval << " s must be positive and finite";
  } else if (!(o.max_age > 0.0) || !std::isfinite(o.max_age) || o.max_age > 60.0) {
    out << "max_age = " << o.max_age << " s must be in (0, 60]";
  } else if (!(o.max_tip_distance > 0.0 && o.max_tip_distance <= kMaxTipDistance)) {
    out << "max_tip_distance = " << shortestDecimal(o.max_tip_distance) << " m must be in (0, " << kMaxTipDistance
        << "]";
  } else if (!(o.max_tension > 0.0 && o.max_tension <= kMaxTension)) {
    out << "max_tension = " << shortestDecimal(o.max_tension) << " N must be in (0, " << kMaxTension << "]";
  } else {
    for (std::size_t i = 0; i < o.tendon_names.size(); ++i) {
      if (o.tendon_names[i].empty()) {
        out << "tendon_names[" << i << "] must not be empty";
        return out.str();
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (o.tendon_names[i] == o.tendon_names[j]) {
          out << "tendon_names: '" << o.tendon_names[i] << "' names two tendons";
          return out.str();
        }
      }
    }
    return std::nullopt;
  }
  return out.str();
}

std::optional<Problem> tensionsFromJointState(const std::vector<std::string>& names, const std::vector<double>& effort,
                                              const std::array<std::string, 4>& tendon_names,
                                              Eigen::Vector4d& tension) {
  if (effort.size() < names.size()) {
    return malformed("the JointState has " + std::to_string(names.size()) + " names but " +
                     std::to_string(effort.size()) + " efforts");
  }
  for (int i = 0; i < 4; ++i) {
    int found = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] != tendon_names[i]) continue;
      ++found;
      tension(i) = effort[k];
    }
    if (found != 1) {
      std::string listed;
      for (const std::string& n : names) listed += (listed.empty() ? "'" : ", '") + n + "'";
      return malformed("the JointState names tendon " + std::to_string(i + 1) + " ('" + tendon_names[i] + "') " +
                       (found == 0 ? "nowhere" : std::to_string(found) + " times") +
                       " (names: " + (listed.empty() ? "none" : listed) + ")");
    }
  }
  return std::nullopt;
}

LimbStateAssembler::LimbStateAssembler(const AssemblerOptions& options)
    : options_(options), max_age_ns_(toNs(options.max_age)), max_interval_ns_(toNs(options.max_interval)) {
  if (const auto problem = validate(options)) throw std::invalid_argument("limb_state_assembler: " + *problem);
}

std::optional<Problem> LimbStateAssembler::fail(Problem problem) {
  record(problem);
  return problem;
}

void LimbStateAssembler::record(const Problem& problem) {
  if (problem.severity == Severity::kError) {
    ++malformed_;
    last_malformed_ = problem.reason;
  } else {
    ++timing_;
    last_timing_ = problem.reason;
  }
}

std::optional<Problem> LimbStateAssembler::checkStamp(const char* what, std::int64_t stamp_ns,
                                                      std::optional<std::int64_t>& last, std::int64_t now_ns) {
  if (stamp_ns <= 0) return fail(malformed(std::string(what) + " has no stamp (0): its time of measurement is needed"));
  if (now_ns - stamp_ns > max_age_ns_) {
    return fail(
        timing(std::string(what) + " is stale: measured " + seconds(now_ns - stamp_ns) + " ago, more than max_age"));
  }
  if (stamp_ns - now_ns > max_age_ns_) {
    return fail(timing(std::string(what) + " is stamped " + seconds(stamp_ns - now_ns) +
                       " in the future (clocks not synchronised?)"));
  }
  if (last && stamp_ns <= *last) {
    return fail(timing(std::string(what) + " is out of order: stamped " + seconds(*last - stamp_ns) +
                       " before (or at) the previous one"));
  }
  last = stamp_ns;
  return std::nullopt;
}

std::optional<Problem> LimbStateAssembler::checkMarker(const MarkerPose& marker, std::int64_t now_ns, TipSample& tip) {
  const Eigen::Vector4d q = marker.orientation.coeffs();
  if (!marker.position.allFinite() || !q.allFinite()) return fail(malformed("the tip pose is not finite"));
  // A motion-capture pose has a unit quaternion; a zero or scaled one is a broken driver, not a rounding error.
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    return fail(
        malformed("the tip pose's orientation is not a unit quaternion (norm " + std::to_string(q.norm()) + ")"));
  }
  const Eigen::Quaterniond orientation = marker.orientation.normalized();
  const Eigen::Vector3d position = marker.position + orientation * options_.tip_offset;
  // stableNorm: the plain norm of a tip at 1e300 m overflows (and is still refused, as infinite).
  if (!(position.stableNorm() <= options_.max_tip_distance)) {
    return fail(malformed("the tip is " + shortestDecimal(position.stableNorm()) + " m from the origin of " +
                          options_.base_frame +
                          ", beyond max_tip_distance = " + shortestDecimal(options_.max_tip_distance) + " m"));
  }
  if (auto problem = checkStamp("the tip pose", marker.stamp_ns, last_tip_ns_, now_ns)) return problem;
  last_tip_arrival_ns_ = now_ns;
  tip.orientation = orientation;
  tip.tip = position;
  tip.stamp_ns = marker.stamp_ns;
  return std::nullopt;
}

std::optional<Problem> LimbStateAssembler::checkTensions(const TensionSample& tensions, std::int64_t now_ns) {
  for (int i = 0; i < 4; ++i) {
    const double t = tensions.tension(i);
    if (!std::isfinite(t)) return fail(malformed("the tension of tendon " + std::to_string(i + 1) + " is not finite"));
    if (t < 0.0) {
      return fail(malformed("the tension of tendon " + std::to_string(i + 1) + " is negative (" + shortestDecimal(t) +
                            " N): a tendon can only pull"));
    }
    if (t > options_.max_tension) {
      return fail(malformed("the tension of tendon " + std::to_string(i + 1) + " is " + shortestDecimal(t) +
                            " N, above max_tension = " + shortestDecimal(options_.max_tension) + " N"));
    }
  }
  if (auto problem = checkStamp("the tensions", tensions.stamp_ns, last_tension_ns_, now_ns)) return problem;
  last_tension_arrival_ns_ = now_ns;
  return std::nullopt;
}

std::optional<Problem> LimbStateAssembler::assemble(const TipSample& tip, const TensionSample& tensions,
                                                    std::int64_t now_ns, AssembledState& state) {
  const std::int64_t gap = std::abs(tip.stamp_ns - tensions.stamp_ns);
  if (gap > max_interval_ns_) {
    return fail(timing("the tip and the tensions are " + seconds(gap) + " apart, more than max_interval"));
  }
  const std::int64_t stamp = std::min(tip.stamp_ns, tensions.stamp_ns);
  if (now_ns - stamp > max_age_ns_) {
    return fail(timing("the pair is stale: measured " + seconds(now_ns - stamp) + " ago, more than max_age"));
  }
  state.tip = tip;
  state.tension = tensions.tension;
  state.stamp_ns = stamp;
  last_state_ns_ = now_ns;
  ++published_;
  return std::nullopt;
}

std::optional<std::string> LimbStateAssembler::staleness(std::int64_t now_ns) const {
  if (last_state_ns_ && now_ns - *last_state_ns_ <= max_age_ns_) return std::nullopt;
  auto input = [&](const char* what, const std::optional<std::int64_t>& arrival) {
    return std::string(what) +
           (arrival ? " last accepted " + seconds(now_ns - *arrival) + " ago" : " none accepted yet");
  };
  std::string since = last_state_ns_ ? "for " + seconds(now_ns - *last_state_ns_) : "yet";
  return "no limb state published " + since + " (" + input("tip:", last_tip_arrival_ns_) + "; " +
         input("tensions:", last_tension_arrival_ns_) + ")";
}

Health LimbStateAssembler::report(std::int64_t now_ns) {
  Health h;
  h.published = published_;
  h.malformed = malformed_;
  h.timing = timing_;
  const unsigned long new_malformed = malformed_ - reported_malformed_, new_timing = timing_ - reported_timing_;
  reported_malformed_ = malformed_;
  reported_timing_ = timing_;
  std::vector<std::string> parts;
  if (new_malformed > 0) {
    h.level = Severity::kError;
    parts.push_back(std::to_string(new_malformed) + " malformed message(s) rejected (last: " + last_malformed_ + ")");
  }
  if (const auto stale = staleness(now_ns)) {
    if (h.level < Severity::kWarn) h.level = Severity::kWarn;
    parts.push_back(*stale);
  }
  if (new_timing > 0) {
    if (h.level < Severity::kWarn) h.level = Severity::kWarn;
    parts.push_back(std::to_string(new_timing) + " message(s) not used for their timing (last: " + last_timing_ + ")");
  }
  if (parts.empty()) {
    h.message = "publishing";
  } else {
    for (std::size_t i = 0; i < parts.size(); ++i) h.message += (i > 0 ? "; " : "") + parts[i];
  }
  return h;
}

}  // namespace sensors
}  // namespace kt_bringup
