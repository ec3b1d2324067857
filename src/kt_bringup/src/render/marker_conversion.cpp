#include "marker_conversion.hpp"

#include "shape_meshes.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>

namespace kt_bringup::render {
namespace {

using visualization_msgs::Marker;

std::string withoutSlash(const std::string& frame) {
  return !frame.empty() && frame.front() == '/' ? frame.substr(1) : frame;
}

Eigen::Vector3d vec(const geometry_msgs::Point& p) { return Eigen::Vector3d(p.x, p.y, p.z); }

std::optional<Rgba> toRgba(const std_msgs::ColorRGBA& c, double alpha_factor) {
  if (!(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a))) return std::nullopt;
  auto unit = [](double v) { return static_cast<float>(std::clamp(v, 0.0, 1.0)); };
  return Rgba{unit(c.r), unit(c.g), unit(c.b), unit(c.a * alpha_factor)};
}

// rviz accepts an all-zero quaternion as the identity (an unset pose) and normalises the others.
std::optional<Eigen::Affine3d> toPose(const geometry_msgs::Pose& pose) {
  const Eigen::Vector3d t = vec(pose.position);
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  if (!t.allFinite() || !q.coeffs().allFinite()) return std::nullopt;
  if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
  return Eigen::Affine3d(Eigen::Translation3d(t) * q.normalized());
}

// One marker's primitives in the store's frame. Returns false when the whole marker is rejected; single bad points
// or triangles of the list types are dropped and counted in `invalid`.
class Converter {
 public:
  Converter(const Marker& m, double alpha, std::size_t& invalid) : m_(m), alpha_(alpha), invalid_(invalid) {}

  bool run(Scene& out) {
    const std::optional<Eigen::Affine3d> pose = toPose(m_.pose);
    base_ = toRgba(m_.color, alpha_);
    if (!pose || !base_) return false;
    pose_ = *pose;
    scale_ = Eigen::Vector3d(m_.scale.x, m_.scale.y, m_.scale.z);
    const bool solid = (scale_.array() > 0.0).all() && scale_.allFinite();
    switch (m_.type) {
      case Marker::ARROW: return arrow(out);
      case Marker::CUBE:
        if (solid) appendBox(out, pose_ * Eigen::Scaling(scale_), *base_);
        return solid;
      case Marker::SPHERE:
        if (solid) out.spheres.push_back({pose_.translation(), pose_.linear() * (0.5 * scale_).asDiagonal(), *base_});
        return solid;
      case Marker::CYLINDER:
        if (solid) appendFrustum(out, pose_ * Eigen::Scaling(scale_), 0.5, 0.5, *base_);
        return solid;
      case Marker::LINE_STRIP:
      case Marker::LINE_LIST: return lines(out);
      case Marker::CUBE_LIST:
      case Marker::SPHERE_LIST: return solid && list(out);
      case Marker::POINTS: return scale_.x() > 0.0 && scale_.y() > 0.0 && std::isfinite(scale_.x()) && list(out);
      case Marker::TRIANGLE_LIST: return solid && triangles(out);
      default: return false;  // the caller has already filtered the unsupported types
    }
  }

 private:
  bool perPoint() const { return m_.colors.size() == m_.points.size(); }
  std::optional<Rgba> pointColour(std::size_t i) const { return perPoint() ? toRgba(m_.colors[i], alpha_) : base_; }
  // A point of the list, in the store's frame; nullopt (counted) when it or its colour is not finite.
  std::optional<Eigen::Vector3d> point(std::size_t i, const Eigen::Affine3d& transform) {
    const Eigen::Vector3d p = transform * vec(m_.points[i]);
    if (p.allFinite() && pointColour(i)) return p;
    ++invalid_;
    return std::nullopt;
  }

  // With two points: from points[0] to points[1], scale = (shaft diameter, head diameter, head length or 0 for
  // rviz's 23 %). Without: along the pose's x, scale = (length, width, height).
  bool arrow(Scene& out) {
    if (m_.points.size() == 2) {
      if (!(scale_.x() > 0.0 && scale_.y() > 0.0 && scale_.z() >= 0.0) || !scale_.allFinite()) return false;
      const Eigen::Vector3d a = vec(m_.points[0]), b = vec(m_.points[1]);
      if (!a.allFinite() || !b.allFinite()) return false;
      const double head = scale_.z() > 0.0 ? scale_.z() : 0.23 * (b - a).norm();
      appendArrow(out, pose_, a, b, scale_.x(), scale_.y(), head, *base_);
      return true;
    }
    if (!m_.points.empty() || !(scale_.array() > 0.0).all() || !scale_.allFinite()) return false;
    appendArrow(out, pose_ * Eigen::Scaling(scale_), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 0.5, 1.0, 0.23,
                *base_);
    return true;
  }

  // Width scale.x; a bad point of a strip breaks it there.
  bool lines(Scene& out) {
    if (!(scale_.x() > 0.0) || !std::isfinite(scale_.x())) return false;
    const bool strip = m_.type == Marker::LINE_STRIP;
    std::optional<Eigen::Vector3d> previous;
    std::size_t previous_index = 0;
    for (std::size_t i = 0; i < m_.points.size(); ++i) {
      const std::optional<Eigen::Vector3d> p = point(i, pose_);
      const bool segment_end = strip ? i > 0 : i % 2 == 1;
      if (p && previous && segment_end) {
        out.lines.push_back({*previous, *p, *pointColour(previous_index), *pointColour(i), scale_.x()});
      }
      previous = p;
      previous_index = i;
    }
    if (!strip && m_.points.size() % 2 == 1) ++invalid_;
    return true;
  }

  // CUBE_LIST and SPHERE_LIST: one shape of size `scale` per point; POINTS: a ball of diameter scale.x per point.
  bool list(Scene& out) {
    const Eigen::Vector3d size =
        m_.type == Marker::POINTS ? Eigen::Vector3d::Constant(scale_.x()) : Eigen::Vector3d(scale_);
    for (std::size_t i = 0; i < m_.points.size(); ++i) {
      const std::optional<Eigen::Vector3d> p = point(i, pose_);
      if (!p) continue;
      if (m_.type == Marker::CUBE_LIST) {
        appendBox(out, Eigen::Translation3d(*p) * pose_.linear() * Eigen::Scaling(size), *pointColour(i));
      } else {
        out.spheres.push_back({*p, pose_.linear() * (0.5 * size).asDiagonal(), *pointColour(i)});
      }
    }
    return true;
  }

  // Points scaled by `scale` and moved by the pose; colours per vertex, per triangle or the marker's.
  bool triangles(Scene& out) {
    const Eigen::Affine3d transform = pose_ * Eigen::Scaling(scale_);
    const std::size_t n = m_.points.size() / 3;
    const bool per_triangle = !perPoint() && m_.colors.size() == n;
    for (std::size_t t = 0; t < n; ++t) {
      Triangle tri;
      bool ok = true;
      for (int k = 0; k < 3 && ok; ++k) {
        const std::size_t i = 3 * t + k;
        tri.vertex[k] = transform * vec(m_.points[i]);
        const std::optional<Rgba> c = per_triangle ? toRgba(m_.colors[t], alpha_) : pointColour(i);
        ok = tri.vertex[k].allFinite() && c;
        if (ok) tri.colour[k] = *c;
      }
      if (!ok) {
        ++invalid_;
        continue;
      }
      const Eigen::Vector3d normal = (tri.vertex[1] - tri.vertex[0]).cross(tri.vertex[2] - tri.vertex[0]);
      if (!(normal.norm() > 0.0)) continue;  // degenerate: covers no pixel, not an error
      tri.normal = {normal, normal, normal};
      out.triangles.push_back(tri);
    }
    if (m_.points.size() % 3 != 0) ++invalid_;
    return true;
  }

  const Marker& m_;
  double alpha_;
  std::size_t& invalid_;
  Eigen::Affine3d pose_;
  Eigen::Vector3d scale_;
  std::optional<Rgba> base_;
};

bool supported(int type) {
  return type >= Marker::ARROW && type <= Marker::TRIANGLE_LIST && type != Marker::TEXT_VIEW_FACING &&
         type != Marker::MESH_RESOURCE;
}

}  // namespace

MarkerStore::MarkerStore(std::string frame, std::map<std::string, double> namespace_alpha)
    : frame_(withoutSlash(frame)), namespace_alpha_(std::move(namespace_alpha)) {}

void MarkerStore::apply(const visualization_msgs::MarkerArray& array) {
  for (const Marker& m : array.markers) apply(m);
}

void MarkerStore::apply(const Marker& m) {
  const std::pair<std::string, int> key{m.ns, m.id};
  switch (m.action) {
    case Marker::DELETEALL: entries_.clear(); return;
    case Marker::DELETE: entries_.erase(key); return;
    case Marker::ADD: break;  // == MODIFY
    default: ++counts_.unsupported; return;
  }
  // A marker that cannot be shown replaces what was shown under its key, as in rviz.
  entries_.erase(key);
  if (withoutSlash(m.header.frame_id) != frame_) {
    ++counts_.wrong_frame;
    return;
  }
  if (!supported(m.type)) {
    ++counts_.unsupported;
    return;
  }
  const auto alpha = namespace_alpha_.find(m.ns);
  Scene scene;
  if (Converter(m, alpha == namespace_alpha_.end() ? 1.0 : alpha->second, counts_.invalid).run(scene)) {
    entries_.emplace(key, std::move(scene));
  } else {
    ++counts_.invalid;
  }
}

Scene MarkerStore::scene() const {
  Scene all;
  for (const auto& entry : entries_) all.append(entry.second);
  return all;
}

}  // namespace kt_bringup::render
