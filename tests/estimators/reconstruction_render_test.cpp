// Sparse reconstruction of a rendered flight: flights/pool_quick.yaml (21 POV-Ray images of the
// pool scene, 547 x 365 px, GSD 8.2 cm, RTK positions) through the whole of reconstruct(), judged
// against the flight's truth, which the estimators never see: the true poses and the true target
// centres projected through them.
//
// Tolerances (issue 5):
//  - every image registers, in one component;
//  - camera-centre RMSE after a similarity onto the true centres below 0.5 GSD (4.1 cm). Measured
//    0.06 GSD. A tighter bound of 0.15 GSD guards the keypoint convention: OpenCV SIFT's quarter-
//    pixel bias, uncorrected, gave 0.34 GSD (lines flown in opposite directions shift apart);
//  - mean reprojection error below 0.5 px (SIFT localises to ~0.1-0.3 px on sharp renders;
//    measured RMSE 0.09 px);
//  - with the GNSS priors the model is in the ENU frame: centres within 3 sigma of the RTK noise
//    (sigma 2.5 cm horizontal, 5 cm vertical, with a slow bias walk) of the truth;
//  - targets measured within 0.3 px of their true projections on average: the checkerboard centre
//    is a sharp saddle (cornerSubPix reaches ~0.1 px on it); the 0.3 px leaves room for the JPEG,
//    the sensor noise and the 6 px radius of a 1 m target at this GSD (measured 0.07 px).
#include <opencv2/imgcodecs.hpp>

#include <map>

#include "../core/test_util.hpp"
#include "pitlab/core/gcp_io.hpp"
#include "pitlab/core/image_list.hpp"
#include "pitlab/estimators/georef.hpp"
#include "pitlab/estimators/reconstruction.hpp"
#include "pitlab/estimators/targets.hpp"
#include "pitlab/scenes/scene.hpp"
#include "pitlab/sim/render.hpp"
#include "pitlab/sim/survey.hpp"
#include "pitlab/validation/poses.hpp"

namespace pitlab::estimators {
namespace {
namespace fs = std::filesystem;

class PoolQuickFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (sim::povray_version().empty()) return;
    // In the build tree, not a temporary folder: the two tests run in separate processes (ctest),
    // one after the other (RESOURCE_LOCK), and the second takes the renders and features from the
    // first's caches instead of rendering again. The outputs are rewritten every time.
    dir_ = new fs::path(fs::path(PITLAB_TEST_CACHE) / "pool_quick");
    const fs::path src = PITLAB_SOURCE_DIR;
    const scenes::BuiltScene s = scenes::build_scene(scenes::load_scene(src / "scenes/pool.yaml"));
    const scenes::SceneFiles files = scenes::write_scene(s, *dir_ / "scene");
    spec_ = new sim::FlightSpec(sim::load_flight(src / "flights/pool_quick.yaml"));
    const sim::SurveyInputs in{s.frame, &s.ground.mesh, s.targets, s.extent.outer, s.mask.outer, files.pov_include};
    flight_ = new sim::FlightResult(sim::run_flight(in, *spec_, *dir_ / "flight", sim::FlightMode::Render));
    truth_targets_ = new GcpSet(s.targets);
    frame_ = s.frame;
  }
  static void TearDownTestSuite() {
    delete dir_, delete spec_, delete flight_, delete truth_targets_;
  }
  void SetUp() override {
    if (!dir_) GTEST_SKIP() << "povray is not installed";
  }

  static Reconstruction run(bool priors) {
    std::vector<ImageInput> images;
    for (const auto& shot : flight_->plan.shots) images.push_back({*dir_ / "flight/images" / shot.name, shot.name, std::nullopt});
    // The logged (noisy RTK) positions, as a user's image list gives them.
    const ImageList list = read_image_list(*dir_ / "flight/images.csv");
    for (std::size_t i = 0; i < images.size(); ++i) images[i].position = list.images[i].position;
    ReconstructionOptions o;
    o.position_priors = priors;
    o.prior_sigma_m = {0.025, 0.025, 0.05};
    o.progress = ProgressStyle::Silent;
    o.cache_dir = *dir_ / "features";
    return reconstruct(images, list.frame, flight_->plan.camera, o);
  }

  static std::vector<validation::NamedPose> estimated(const Reconstruction& r) {
    std::vector<validation::NamedPose> out;
    const SfmResult& m = r.components.front().model;
    for (std::size_t i = 0; i < r.images.size(); ++i)
      if (m.poses[i]) out.push_back({r.images[i].name, *m.poses[i]});
    return out;
  }
  static std::vector<validation::NamedPose> truth() {
    std::vector<validation::NamedPose> out;
    for (const auto& s : flight_->plan.shots) out.push_back({s.name, s.pose});
    return out;
  }

  static inline fs::path* dir_ = nullptr;
  static inline sim::FlightSpec* spec_ = nullptr;
  static inline sim::FlightResult* flight_ = nullptr;
  static inline GcpSet* truth_targets_ = nullptr;
  static inline Frame frame_;
};

TEST_F(PoolQuickFlight, EveryImageRegistersTheShapeIsTrueAndGcpsGeoreferenceIt) {
  const Reconstruction r = run(false);
  ASSERT_EQ(r.components.size(), 1u);
  EXPECT_TRUE(r.unregistered.empty());
  const SfmResult& m = r.components.front().model;
  ASSERT_EQ(m.registered(), static_cast<int>(flight_->plan.shots.size()));
  EXPECT_FALSE(m.georeferenced);
  EXPECT_LT(m.reprojection_rmse_px, 0.5);
  const double gsd = flight_->plan.rendered_gsd_m;
  const auto acc = validation::pose_accuracy(estimated(r), truth(), validation::PoseAlignment::Similarity);
  RecordProperty("centre_rmse_gsd", std::to_string(acc.centre_rmse_m / gsd));
  EXPECT_LT(acc.centre_rmse_m, 0.5 * gsd);
  EXPECT_LT(acc.centre_rmse_m, 0.15 * gsd) << "a quarter-pixel keypoint bias gives 0.34 GSD";
  EXPECT_LT(acc.rotation_rmse_deg, 0.05);

  // Georeferencing this free network with the surveyed targets, both methods (issue 7): targets
  // predicted through the similarity from the model's centres onto the GNSS positions (as
  // `reconstruct --targets` does without priors), measured, then Helmert after SfM and the
  // GCP-constrained adjustment. Check points against their true positions: the goal of seed 002's
  // rules of thumb, RMSE_H <= 0.5 GSD and RMSE_V <= 1 GSD (measured 0.23 / 0.27 and 0.24 / 0.29).
  const Similarity3 model_from_enu = model_from_positions(r, r.components.front());
  const GcpSet surveyed = read_gcp_csv(*dir_ / "flight/gcps.csv");
  std::vector<TargetPoint> predicted;
  for (const auto& g : surveyed.points) predicted.push_back({g.id, model_from_enu * g.position});
  std::vector<fs::path> paths;
  for (const auto& i : r.images) paths.push_back(i.path);
  TargetOptions to;
  to.model_units_per_m = model_from_enu.scale;
  const auto obs = measure_targets(paths, m.poses, m.camera, predicted, to);
  BundleProblem free;
  free.camera = m.camera;
  for (const auto& p : m.poses) free.poses.push_back(*p);
  free.points = m.points;
  free.observations = m.observations;
  for (const GeorefMethod method : {GeorefMethod::Helmert, GeorefMethod::GcpBundle}) {
    GeorefOptions go;
    go.method = method;
    const GeorefResult g = georeference(free, surveyed, obs, go);
    double h = 0.0, v = 0.0;
    int n = 0;
    for (const auto& t : g.targets) {
      if (t.role != GcpRole::Check) continue;
      const Eigen::Vector3d e = t.estimated - truth_targets_->find(t.id)->position;
      h += e.head<2>().squaredNorm(), v += e.z() * e.z(), ++n;
    }
    ASSERT_EQ(n, 3) << to_string(method);
    RecordProperty(std::string("check_rmse_h_gsd_") + to_string(method), std::to_string(std::sqrt(h / n) / gsd));
    RecordProperty(std::string("check_rmse_v_gsd_") + to_string(method), std::to_string(std::sqrt(v / n) / gsd));
    EXPECT_LT(std::sqrt(h / n), 0.5 * gsd) << to_string(method);
    EXPECT_LT(std::sqrt(v / n), 1.0 * gsd) << to_string(method);
  }
}

TEST_F(PoolQuickFlight, PriorsPutTheModelInEnuAndTargetsAreMeasuredToSubpixel) {
  const Reconstruction r = run(true);
  ASSERT_FALSE(r.components.empty());
  const SfmResult& m = r.components.front().model;
  ASSERT_TRUE(m.georeferenced);
  EXPECT_EQ(m.registered(), static_cast<int>(flight_->plan.shots.size()));
  const auto acc = validation::pose_accuracy(estimated(r), truth(), validation::PoseAlignment::None);
  EXPECT_LT(acc.centre_rmse_h_m, 3 * 0.025);
  EXPECT_LT(acc.centre_rmse_v_m, 3 * 0.05);

  // Targets, predicted from the estimated poses and the surveyed coordinates (as a surveyor has
  // them), measured in the images, compared with the true centres through the true poses.
  const GcpSet surveyed = read_gcp_csv(*dir_ / "flight/gcps.csv");
  std::vector<TargetPoint> targets;
  for (const auto& g : surveyed.points) targets.push_back({g.id, g.position});
  std::vector<fs::path> paths;
  for (const auto& i : r.images) paths.push_back(i.path);
  const auto obs = measure_targets(paths, m.poses, m.camera, targets, {});
  const Camera& cam = flight_->plan.camera;
  double sum = 0.0;
  int n = 0, expected = 0;
  for (const auto& s : flight_->plan.shots)
    for (const auto& t : truth_targets_->points) {
      const auto px = cam.project(s.pose.cam_from_world_point(t.position));
      const double radius = 0.5 * cam.fx_px / s.pose.cam_from_world_point(t.position).z();
      expected += px && px->x() > radius && px->y() > radius && px->x() < cam.width_px - 1 - radius && px->y() < cam.height_px - 1 - radius;
    }
  for (const auto& ob : obs) {
    const auto& shot = flight_->plan.shots[static_cast<std::size_t>(ob.image)];
    const auto px = cam.project(shot.pose.cam_from_world_point(truth_targets_->find(ob.id)->position));
    ASSERT_TRUE(px);
    sum += (ob.pixel - *px).norm(), ++n;
  }
  ASSERT_GT(n, 0);
  RecordProperty("target_mean_error_px", std::to_string(sum / n));
  EXPECT_GE(n, 0.8 * expected) << "targets found in most images that show them whole";
  EXPECT_LT(sum / n, 0.3);

  // Predictions 0.8 m off (the targets' coordinates shifted, as a DGPS-class frame would put them:
  // 10 px at 8.2 cm GSD, beyond the default window of 0.6 x the 6 px radius): found only when the
  // window widens to 3 x a 0.5 m position sigma, and then at the true centres again.
  std::vector<TargetPoint> off = targets;
  for (auto& t : off) t.position += Eigen::Vector3d(0.6, -0.53, 0.0);
  // Mean distance of measured centres from the true centres projected through the true poses.
  auto mean_error_px = [&](const std::vector<TargetObservation>& found) {
    double sum = 0.0;
    for (const auto& ob : found) {
      const auto& shot = flight_->plan.shots[static_cast<std::size_t>(ob.image)];
      sum += (ob.pixel - *cam.project(shot.pose.cam_from_world_point(truth_targets_->find(ob.id)->position))).norm();
    }
    return sum / static_cast<double>(std::max<std::size_t>(1, found.size()));
  };
  const auto narrow = measure_targets(paths, m.poses, m.camera, off, {});
  TargetOptions wide;
  wide.position_sigma_m = 0.5;
  const auto found = measure_targets(paths, m.poses, m.camera, off, wide);
  EXPECT_LT(narrow.size(), 0.2 * obs.size());
  EXPECT_GE(found.size(), 0.9 * obs.size());
  EXPECT_LT(mean_error_px(found), 0.3);

  // Camera positions known to metres (autonomous GNSS, 3 m): a window of 3 x 3 m = 9 m (110 px), reaching
  // past the 547 x 365 px frame and holding the texture's own saddles; the checkerboard test picks
  // the target among them, at the true centres again.
  TargetOptions metres;
  metres.position_sigma_m = 3.0;
  const auto far = measure_targets(paths, m.poses, m.camera, off, metres);
  EXPECT_GE(far.size(), 0.9 * obs.size());
  EXPECT_LT(mean_error_px(far), 0.3);
}

}  // namespace
}  // namespace pitlab::estimators
