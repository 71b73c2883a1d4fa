#include "pitlab/validation/poses.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "pitlab/core/colmap_io.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/core/error.hpp"

namespace pitlab::validation {
using json = nlohmann::json;

std::vector<NamedPose> read_poses(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) {
    std::vector<NamedPose> out;
    for (const auto& im : read_colmap_text(path).images) out.push_back({im.name, im.pose});
    return out;
  }
  const json j = read_json(path);
  const std::string schema = j.value("schema", "");
  const char* list = schema == "pitlab.reconstruction" || schema == "pitlab.true_poses" ? "images" : nullptr;
  if (!list) throw InputError({path.string()}, "expected a pitlab.reconstruction or pitlab.true_poses file, schema is '" + schema + "'");
  std::vector<NamedPose> out;
  try {
    for (const auto& e : j.at(list)) {
      if (!e.contains("centre_m")) continue;  // an unregistered image
      NamedPose p;
      p.name = e.at("name").get<std::string>();
      for (int i = 0; i < 3; ++i) p.pose.centre[i] = e.at("centre_m").at(static_cast<std::size_t>(i)).get<double>();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          p.pose.world_from_cam(r, c) = e.at("world_from_cam").at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
      if (!p.pose.centre.allFinite() || !p.pose.world_from_cam.allFinite())
        throw InputError({path.string(), 0, 0, "image '" + p.name + "'"}, "non-finite pose");
      out.push_back(std::move(p));
    }
  } catch (const json::exception& e) {
    throw InputError({path.string(), 0, 0, std::string("'") + list + "'"}, std::string("malformed pose entry: ") + e.what());
  }
  return out;
}

PoseAccuracy pose_accuracy(const std::vector<NamedPose>& estimated, const std::vector<NamedPose>& truth, PoseAlignment alignment) {
  std::map<std::string, const Pose*> est;
  for (const auto& e : estimated) est[e.name] = &e.pose;
  std::vector<std::pair<const NamedPose*, const Pose*>> common;
  PoseAccuracy a;
  a.alignment = alignment;
  for (const auto& t : truth) {
    const auto it = est.find(t.name);
    if (it == est.end()) a.missing.push_back(t.name);
    else common.emplace_back(&t, it->second);
  }
  const std::size_t need = alignment == PoseAlignment::Similarity ? 3 : 1;
  if (common.size() < need)
    throw InputError({}, fmt::format("only {} images are common to the estimate and the truth (need {})", common.size(), need));
  if (alignment == PoseAlignment::Similarity) {
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(common.size())), dst(3, static_cast<Eigen::Index>(common.size()));
    for (std::size_t k = 0; k < common.size(); ++k)
      src.col(static_cast<Eigen::Index>(k)) = common[k].second->centre, dst.col(static_cast<Eigen::Index>(k)) = common[k].first->pose.centre;
    const Eigen::Matrix4d m = Eigen::umeyama(src, dst, true);
    // Centres on one line (a single strip) leave the rotation about it free.
    const Eigen::Matrix3Xd centred = dst.colwise() - dst.rowwise().mean();
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
    a.rotation_determined = sv(1) > 1e-3 * sv(0);
    const double s = std::cbrt(m.topLeftCorner<3, 3>().determinant());
    a.truth_from_estimate = {s, m.topLeftCorner<3, 3>() / s, m.topRightCorner<3, 1>()};
  }
  const Similarity3& t = a.truth_from_estimate;
  double sh = 0.0, sv = 0.0, sr = 0.0;
  for (const auto& [truth_pose, est_pose] : common) {
    PoseError e;
    e.name = truth_pose->name;
    e.centre_m = t * est_pose->centre - truth_pose->pose.centre;
    const Eigen::Matrix3d d = truth_pose->pose.world_from_cam.transpose() * (t.rotation * est_pose->world_from_cam);
    e.rotation_deg = Eigen::AngleAxisd(d).angle() * 180.0 / std::numbers::pi;
    sh += e.centre_m.head<2>().squaredNorm(), sv += e.centre_m.z() * e.centre_m.z(), sr += e.rotation_deg * e.rotation_deg;
    a.errors.push_back(e);
  }
  const double n = static_cast<double>(common.size());
  a.compared = static_cast<int>(common.size());
  a.centre_rmse_h_m = std::sqrt(sh / n), a.centre_rmse_v_m = std::sqrt(sv / n), a.centre_rmse_m = std::sqrt((sh + sv) / n);
  a.rotation_rmse_deg = a.rotation_determined ? std::sqrt(sr / n) : std::numeric_limits<double>::quiet_NaN();
  return a;
}

SimilarityError similarity_error(const Similarity3& estimate, const Similarity3& truth) {
  constexpr double kArcsec = 206264.80624709636;
  const Eigen::AngleAxisd r(estimate.rotation * truth.rotation.transpose());
  return {estimate.translation - truth.translation, r.angle() * r.axis() * kArcsec, std::log(estimate.scale / truth.scale) * 1e6};
}

}  // namespace pitlab::validation
