// Similarity transform y = scale * R * x + t between two frames, named by direction at the use site
// (`enu_from_model`, `ref_from_mov`). Rigid transforms have scale = 1.
//
// The stored form is the full rotation matrix, which is convention-free. The small-angle Helmert
// parameters (position-vector vs coordinate-frame sign conventions, EPSG methods 1033 and 1032) are
// produced only at input/output by the Helmert estimator, through one tested conversion.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pitlab {

struct Similarity3 {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return scale * (rotation * x) + translation; }
  // (this * other)(x) = this(other(x))
  Similarity3 operator*(const Similarity3& o) const {
    return {scale * o.scale, rotation * o.rotation, scale * (rotation * o.translation) + translation};
  }
  Similarity3 inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {1.0 / scale, rt, -(rt * translation) / scale};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = scale * rotation;
    m.topRightCorner<3, 1>() = translation;
    return m;
  }
  static Similarity3 rigid(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) { return {1.0, r, t}; }
};

}  // namespace pitlab
