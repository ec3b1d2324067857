#include "bag_report/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace kt_bringup {
namespace {

bool sameTensions(const Tension4& a, const Tension4& b, double tolerance) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(std::abs(a[i] - b[i]) <= tolerance)) return false;
  }
  return true;
}

bool allFinite(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

double TrackingRow::error() const {
  if (!reached) return std::numeric_limits<double>::quiet_NaN();
  return std::hypot(reached->tip[0] - target.point[0], reached->tip[1] - target.point[1],
                    reached->tip[2] - target.point[2]);
}

std::vector<TrackingRow> pairTracking(const std::vector<GoalEvent>& goals, const std::vector<CommandEvent>& commands,
                                      const std::vector<StateEvent>& states, double tension_tolerance) {
  // Indexed once, so that a long session (states at 20 Hz for hours) pairs in O((goals + states) log states).
  struct Commanded {
    int count = 0;
    const CommandEvent* last = nullptr;
  };
  std::unordered_map<std::int64_t, Commanded> by_stamp;
  for (const CommandEvent& c : commands) {
    Commanded& entry = by_stamp[c.stamp_ns];
    ++entry.count;
    if (!entry.last || c.time >= entry.last->time) entry.last = &c;
  }
  std::vector<const StateEvent*> by_time;
  for (const StateEvent& s : states) by_time.push_back(&s);
  std::stable_sort(by_time.begin(), by_time.end(),
                   [](const StateEvent* a, const StateEvent* b) { return a->time < b->time; });

  std::vector<TrackingRow> rows;
  for (const GoalEvent& goal : goals) {
    TrackingRow row;
    row.goal = static_cast<int>(rows.size()) + 1;
    row.target = goal;
    if (!allFinite(goal.point)) {
      row.problem = "goal is not finite";
      rows.push_back(row);
      continue;
    }
    const auto found = by_stamp.find(goal.stamp_ns);
    if (found == by_stamp.end()) {
      row.problem = "no command";
      rows.push_back(row);
      continue;
    }
    const CommandEvent& last = *found->second.last;
    row.commands = found->second.count;
    row.tension = last.tension;
    auto s = std::upper_bound(by_time.begin(), by_time.end(), last.time,
                              [](double t, const StateEvent* state) { return t < state->time; });
    while (s != by_time.end() && !sameTensions((*s)->tension, last.tension, tension_tolerance)) ++s;
    if (s == by_time.end()) {
      row.problem = "no limb state after the command";
    } else if (!goal.frame.empty() && !(*s)->frame.empty() && goal.frame != (*s)->frame) {
      row.problem = "goal in " + goal.frame + ", state in " + (*s)->frame;
    } else if (!allFinite((*s)->tip)) {
      row.problem = "limb state tip is not finite";
    } else {
      row.reached = **s;
    }
    rows.push_back(row);
  }
  return rows;
}

TrackingSummary summarize(const std::vector<TrackingRow>& rows) {
  TrackingSummary s;
  s.goals = static_cast<int>(rows.size());
  double sum = 0.0, sum_sq = 0.0;
  for (const TrackingRow& row : rows) {
    if (!row.reached) continue;
    const double e = row.error();
    ++s.reached;
    sum += e;
    sum_sq += e * e;
    s.max = std::max(s.max, e);
  }
  if (s.reached > 0) {
    s.mean = sum / s.reached;
    s.std = std::sqrt(std::max(0.0, sum_sq / s.reached - s.mean * s.mean));
  }
  return s;
}

void writeTrackingCsv(std::ostream& out, const std::vector<TrackingRow>& rows) {
  out << "goal,stamp_ns,goal_x_m,goal_y_m,goal_z_m,commands,T1_N,T2_N,T3_N,T4_N,tip_x_m,tip_y_m,tip_z_m,error_mm,"
         "converged,problem\n";
  for (const TrackingRow& row : rows) {
    std::ostringstream line;
    line << std::setprecision(9) << std::fixed;
    line << row.goal << ',' << row.target.stamp_ns;
    for (double v : row.target.point) line << ',' << v;
    line << ',' << row.commands;
    line << std::defaultfloat << std::setprecision(17);
    for (std::size_t i = 0; i < 4; ++i) {
      line << ',';
      if (row.tension) line << (*row.tension)[i];
    }
    line << std::fixed << std::setprecision(9);
    for (std::size_t i = 0; i < 3; ++i) {
      line << ',';
      if (row.reached) line << row.reached->tip[i];
    }
    line << ',';
    if (row.reached) line << std::setprecision(3) << row.error() * 1e3;
    line << ',' << (row.reached ? (row.reached->converged ? "1" : "0") : "") << ',' << row.problem;
    out << line.str() << '\n';
  }
}

std::string summaryLine(const TrackingSummary& s) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "goals " << s.goals << ", reached " << s.reached << ", error mean "
      << s.mean * 1e3 << " mm, std " << s.std * 1e3 << " mm, max " << s.max * 1e3 << " mm";
  return out.str();
}

void writeTrackingReport(const kt_common::OutputTarget& target, const std::vector<TrackingRow>& rows) {
  kt_common::writeOutputStream(target, [&](std::ostream& out) {
    writeTrackingCsv(out, rows);
    out << "# " << summaryLine(summarize(rows)) << '\n';
  });
}

void writeTrackingReport(const std::string& path, const std::vector<TrackingRow>& rows) {
  writeTrackingReport(kt_common::OutputTarget{path, true, {}, true}, rows);
}

}  // namespace kt_bringup
