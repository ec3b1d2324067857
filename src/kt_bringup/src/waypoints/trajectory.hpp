// Goal trajectories for the tip of the limb, in limb_base, metres. ROS-free.
//
// Shapes: a circle and a figure-eight (lemniscate of Gerono) of a given centre, radius and plane; random reachable
// points (the tips of random tensions, solved by the simulator library); points read from a file.
//
// Why "on the shell": the limb is inextensible and co-contraction does not shorten it, so its tips do not fill a
// volume but a surface of revolution about +x (the hanging limb's "curled shell": at lateral distance r from the
// axis the tip sits at one x on the outer branch). A plane curve is reachable only where it lies on that surface;
// ShellProfile lifts a point onto it, keeping y and z and moving x.
#pragma once

#include <kt_cosserat_sim/forward_solver.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_bringup {

using Point = Eigen::Vector3d;

// Bad options or a bad waypoint file; the message names the option or the file and line.
class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Plane { kYZ, kXZ, kXY };
// "yz", "xz" or "xy" (case-insensitive); throws TrajectoryError.
Plane parsePlane(const std::string& text);

// `count` points (>= 1) evenly spaced in the curve parameter over one period, the first at angle 0:
//   circle:        centre + radius (cos t u + sin t v)
//   figure-eight:  centre + radius (sin t u + sin t cos t v)    (lobes along u, half-height radius / 2 along v)
// where (u, v) are the plane's axes in order: yz -> (y, z), xz -> (x, z), xy -> (x, y). Throws TrajectoryError for a
// radius that is not finite and positive, a non-finite centre or count < 1.
std::vector<Point> circle(const Point& centre, double radius, Plane plane, int count);
std::vector<Point> figureEight(const Point& centre, double radius, Plane plane, int count);

// Waypoint file: one "x y z" per line (metres), separated by blanks, tabs or commas; '#' starts a comment (also
// after the numbers); blank lines are skipped (kt_common's CSV reader). Throws TrajectoryError "<source>:<line>:
// <problem>" for a line that is not three finite numbers or is longer than 4096 characters, and for a file without
// points.
std::vector<Point> parseWaypoints(std::istream& in, const std::string& source);
std::vector<Point> loadWaypointFile(const std::string& path);

// The tips of `count` random tension vectors, each tension uniform in [0, model.max_tension], solved by the
// simulator with `model`; the same seed gives the same points. Unconverged solves are drawn again.
std::vector<Point> randomReachablePoints(int count, std::uint32_t seed, const kt_cosserat_sim::LimbModel& model);

// The tip's x as a function of its distance r from the limb's axis, on the outer branch of the shell (a single tendon
// pulled from 0 up to the tension of the widest reach). Solved once per call by bisection on the tension.
class ShellProfile {
 public:
  // Throws std::invalid_argument for an invalid model.
  explicit ShellProfile(const kt_cosserat_sim::LimbModel& model);
  double maxRadius() const { return max_radius_; }
  // Keeps y and z, moves x onto the shell; throws TrajectoryError when sqrt(y^2 + z^2) > maxRadius().
  Point lift(const Point& point) const;

 private:
  Point tipForTension(double tension) const;

  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
  double widest_tension_ = 0.0;  // N on one tendon, where the lateral reach is largest
  double max_radius_ = 0.0;      // m
};

}  // namespace kt_bringup
