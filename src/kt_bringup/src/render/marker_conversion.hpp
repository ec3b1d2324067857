// visualization_msgs markers to a render Scene, the way rviz's MarkerArray display keeps them: one entry per
// (ns, id), replaced by ADD/MODIFY, removed by DELETE, all removed by DELETEALL. Message types only (no roscpp, no
// tf): markers must be in the store's frame; others are skipped and counted.
#pragma once

#include "marker_scene.hpp"

#include <visualization_msgs/MarkerArray.h>

#include <cstddef>
#include <map>
#include <string>
#include <utility>

namespace kt_bringup::render {

// What was skipped so far (markers or, for the list types, single points/triangles), never a reason to throw.
struct ConversionCounts {
  std::size_t wrong_frame = 0;  // markers in another frame than the store's
  std::size_t unsupported = 0;  // TEXT_VIEW_FACING, MESH_RESOURCE, unknown types and actions
  std::size_t invalid = 0;      // non-finite pose/points/colours, zero or negative scale, bad point counts
  std::size_t total() const { return wrong_frame + unsupported + invalid; }
};

class MarkerStore {
 public:
  // `frame`: the one frame drawn (a leading '/' is ignored on both sides). `namespace_alpha`: opacity factors by
  // namespace, e.g. {"limb_tube", 0.5} to see the tendons inside the tube.
  explicit MarkerStore(std::string frame, std::map<std::string, double> namespace_alpha = {});

  void apply(const visualization_msgs::MarkerArray& array);
  void apply(const visualization_msgs::Marker& marker);

  // Every stored marker's primitives, in (ns, id) order.
  Scene scene() const;
  // Markers currently shown; whether (ns, id) is one of them.
  std::size_t size() const { return entries_.size(); }
  bool contains(const std::string& ns, int id) const { return entries_.count({ns, id}) > 0; }
  const ConversionCounts& counts() const { return counts_; }
  const std::string& frame() const { return frame_; }

 private:
  std::string frame_;
  std::map<std::string, double> namespace_alpha_;
  std::map<std::pair<std::string, int>, Scene> entries_;
  ConversionCounts counts_;
};

}  // namespace kt_bringup::render
