// Pose of a camera: the rotation from camera axes to world axes and the projection centre in world
// coordinates, so that point_in_world = world_from_cam * point_in_cam + centre.
// Camera axes follow camera.hpp (x right, y down, z viewing direction).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pitlab {

struct Pose {
  Eigen::Matrix3d world_from_cam = Eigen::Matrix3d::Identity();  // rotation, orthonormal, det = +1
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();              // projection centre in world frame

  Eigen::Vector3d cam_from_world_point(const Eigen::Vector3d& p_world) const {
    return world_from_cam.transpose() * (p_world - centre);
  }
  Eigen::Vector3d world_from_cam_point(const Eigen::Vector3d& p_cam) const { return world_from_cam * p_cam + centre; }
  Eigen::Vector3d viewing_direction() const { return world_from_cam.col(2); }

  // A camera at `centre` looking at `target`, image "up" (-y) as close as possible to `up_hint`.
  // Used for nadir and oblique views; a nadir view needs an up_hint that is not vertical.
  static Pose look_at(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, const Eigen::Vector3d& up_hint);
};

inline Pose Pose::look_at(const Eigen::Vector3d& c, const Eigen::Vector3d& target, const Eigen::Vector3d& up_hint) {
  const Eigen::Vector3d z = (target - c).normalized();
  const Eigen::Vector3d x = z.cross(up_hint).normalized();  // image right = forward x up
  const Eigen::Vector3d y = z.cross(x);                     // image down
  Pose p;
  p.world_from_cam.col(0) = x;
  p.world_from_cam.col(1) = y;
  p.world_from_cam.col(2) = z;
  p.centre = c;
  return p;
}

}  // namespace pitlab
