#include "waypoints/trajectory.hpp"

#include "kt_common/csv_reader.hpp"
#include "kt_common/numbers.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

namespace kt_bringup {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// The plane's two axes, in the order the shapes use them.
std::pair<Point, Point> axes(Plane plane) {
  switch (plane) {
    case Plane::kYZ: return {Point::UnitY(), Point::UnitZ()};
    case Plane::kXZ: return {Point::UnitX(), Point::UnitZ()};
    case Plane::kXY: return {Point::UnitX(), Point::UnitY()};
  }
  throw TrajectoryError("unknown plane");
}

void checkShape(const Point& centre, double radius, int count) {
  if (!centre.allFinite()) throw TrajectoryError("the centre must be finite");
  if (!std::isfinite(radius) || radius <= 0.0) {
    throw TrajectoryError("the radius must be finite and positive, got " + std::to_string(radius));
  }
  if (count < 1) throw TrajectoryError("count must be at least 1, got " + std::to_string(count));
}

}  // namespace

Plane parsePlane(const std::string& text) {
  std::string key;
  for (char c : text) key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (key == "yz") return Plane::kYZ;
  if (key == "xz") return Plane::kXZ;
  if (key == "xy") return Plane::kXY;
  throw TrajectoryError("unknown plane '" + text + "' (expected yz, xz or xy)");
}

std::vector<Point> circle(const Point& centre, double radius, Plane plane, int count) {
  checkShape(centre, radius, count);
  const auto [u, v] = axes(plane);
  std::vector<Point> points;
  for (int k = 0; k < count; ++k) {
    const double t = kTwoPi * k / count;
    points.push_back(centre + radius * (std::cos(t) * u + std::sin(t) * v));
  }
  return points;
}

std::vector<Point> figureEight(const Point& centre, double radius, Plane plane, int count) {
  checkShape(centre, radius, count);
  const auto [u, v] = axes(plane);
  std::vector<Point> points;
  for (int k = 0; k < count; ++k) {
    const double t = kTwoPi * k / count;
    points.push_back(centre + radius * (std::sin(t) * u + std::sin(t) * std::cos(t) * v));
  }
  return points;
}

std::vector<Point> parseWaypoints(std::istream& in, const std::string& source) {
  kt_common::CsvFormat format;
  format.separator = kt_common::CsvSeparator::kCommaOrBlanks;
  kt_common::CsvReader reader(in, source, format);
  std::vector<Point> points;
  try {
    while (reader.next()) {
      const std::vector<std::string>& fields = reader.fields();
      const std::string where = reader.where() + ": ";
      if (fields.size() != 3) {
        throw TrajectoryError(where + "expected 3 numbers \"x y z\" (m), got " + std::to_string(fields.size()) +
                              " fields");
      }
      Point p;
      for (int i = 0; i < 3; ++i) {
        const std::optional<double> value = kt_common::parseFiniteDouble(fields[static_cast<std::size_t>(i)]);
        if (!value)
          throw TrajectoryError(where + "'" + fields[static_cast<std::size_t>(i)] + "' is not a finite number");
        p[i] = *value;
      }
      points.push_back(p);
    }
  } catch (const kt_common::CsvError& e) {
    throw TrajectoryError(e.what());
  }
  if (points.empty()) throw TrajectoryError(source + ": no waypoints (expected lines \"x y z\" in metres)");
  return points;
}

std::vector<Point> loadWaypointFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TrajectoryError(path + ": cannot open the waypoint file");
  return parseWaypoints(in, path);
}

std::vector<Point> randomReachablePoints(int count, std::uint32_t seed, const kt_cosserat_sim::LimbModel& model) {
  if (count < 1) throw TrajectoryError("count must be at least 1, got " + std::to_string(count));
  auto solver = kt_cosserat_sim::makeForwardSolver(model, kt_cosserat_sim::SolverOptions{});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> tension(0.0, model.max_tension);
  std::vector<Point> points;
  // A solve of the default model converges for every admissible tension; the bound only guards a pathological model.
  for (int attempts = 0; static_cast<int>(points.size()) < count; ++attempts) {
    if (attempts > 10 * count) throw TrajectoryError("the simulator did not converge for the random tensions");
    kt_cosserat_sim::Tensions t;
    for (int i = 0; i < t.size(); ++i) t[i] = tension(rng);
    const kt_cosserat_sim::RodSolution solution = solver->solve(t);
    if (solution.converged) points.push_back(solution.tipPosition());
  }
  return points;
}

ShellProfile::ShellProfile(const kt_cosserat_sim::LimbModel& model)
    : solver_(kt_cosserat_sim::makeForwardSolver(model, kt_cosserat_sim::SolverOptions{})) {
  // The lateral reach rises with the tension of one tendon, peaks (the limb curls back beyond) and falls again:
  // a coarse scan then a golden-section search find the peak.
  const double max_tension = model.max_tension;
  const int scan = 40;
  int best = 0;
  for (int k = 0; k <= scan; ++k) {
    const double r = tipForTension(max_tension * k / scan).y();
    if (r > max_radius_) max_radius_ = r, best = k;
  }
  double lo = max_tension * std::max(0, best - 1) / scan, hi = max_tension * std::min(scan, best + 1) / scan;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  while (hi - lo > 1e-6) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (tipForTension(a).y() < tipForTension(b).y())
      lo = a;
    else
      hi = b;
  }
  widest_tension_ = 0.5 * (lo + hi);
  max_radius_ = tipForTension(widest_tension_).y();
}

Point ShellProfile::tipForTension(double tension) const {
  kt_cosserat_sim::Tensions t = kt_cosserat_sim::Tensions::Zero();
  t[0] = tension;  // tendon 1 bends the tip toward +y; by the symmetry of revolution any direction has the same x(r)
  const kt_cosserat_sim::RodSolution solution = solver_->solve(t);
  if (!solution.converged) throw TrajectoryError("the simulator did not converge: " + solution.message);
  return solution.tipPosition();
}

Point ShellProfile::lift(const Point& point) const {
  const double r = std::hypot(point.y(), point.z());
  if (!(r <= max_radius_)) {
    throw TrajectoryError("the point (" + std::to_string(point.x()) + ", " + std::to_string(point.y()) + ", " +
                          std::to_string(point.z()) + ") m is " + std::to_string(r) +
                          " m from the limb's axis; the tip reaches at most " + std::to_string(max_radius_) + " m");
  }
  double lo = 0.0, hi = widest_tension_;
  for (int k = 0; k < 60 && hi - lo > 1e-12; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (tipForTension(mid).y() < r)
      lo = mid;
    else
      hi = mid;
  }
  return {tipForTension(0.5 * (lo + hi)).x(), point.y(), point.z()};
}

}  // namespace kt_bringup
