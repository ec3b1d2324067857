// The limb as rviz markers: a shaded tapered tube, the four tendons and the tip. Message types only.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/rod_solution.hpp"

#include <std_msgs/ColorRGBA.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Core>

#include <array>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

struct RodMarkerOptions {
  int tube_sides = 16;                                                 // vertices around each ring of the tube
  std::array<float, 4> tube_rgba = {0.93f, 0.62f, 0.45f, 1.0f};        // silicone
  double ambient = 0.35;                                               // share of the colour that is not shaded
  Eigen::Vector3d light_direction = Eigen::Vector3d(-0.4, 0.5, 0.77);  // towards the light, in the marker frame
  double tendon_width = 0.0015;                                        // m
  double tip_diameter_factor = 1.4;                                    // tip sphere diameter / tip diameter of the rod
};

// Namespaces and ids of the markers.
constexpr const char* kTubeNamespace = "limb_tube";
constexpr const char* kTendonNamespace = "limb_tendons";  // ids 1..4: tendon i
constexpr const char* kTipNamespace = "limb_tip";

// Vertices of the tube's TRIANGLE_LIST for `nodes` rings of `sides` vertices: the mantle and both end caps.
constexpr std::size_t tubeVertexCount(std::size_t nodes, std::size_t sides) {
  return nodes < 2 ? 0 : 6 * sides * (nodes - 1) + 2 * 3 * sides;
}

// Markers of a solved shape in header.frame_id: the tube (TRIANGLE_LIST, radius from the geometry along s, one
// colour per vertex shaded with a fixed light), tendons 1-4 (LINE_STRIP through tendon_paths, colour saturating with
// the tension up to max_tension) and the tip (SPHERE at p(L): green when the last solve converged, red when it failed
// and the shape shown is the last good one). All markers are frame-locked and never expire.
visualization_msgs::MarkerArray makeRodMarkers(const RodSolution& shape, const LimbModel& model, bool last_converged,
                                               const std_msgs::Header& header, const RodMarkerOptions& options = {});

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
