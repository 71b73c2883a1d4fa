// Open3D's point-to-plane ICP with a Tukey robust loss on the same subsamples as pitlab (1 % of
// the moving cloud, 3 % of the reference): open3d_icp REF.ply MOV.ply OUT.txt.
#include <open3d/Open3D.h>

#include <chrono>
#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: open3d_icp REF.ply MOV.ply OUT.txt\n";
    return 2;
  }
  namespace reg = open3d::pipelines::registration;
  const auto ref = open3d::io::CreatePointCloudFromFile(argv[1]);
  const auto mov = open3d::io::CreatePointCloudFromFile(argv[2]);
  if (!ref || !mov || ref->IsEmpty() || mov->IsEmpty()) return 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto fraction = [](const open3d::geometry::PointCloud& c, double f) { return std::min(1.0, std::max(100000.0 * f / 0.01, f * c.points_.size()) / c.points_.size()); };
  const auto ref_s = ref->RandomDownSample(fraction(*ref, 0.03));
  const auto mov_s = mov->RandomDownSample(fraction(*mov, 0.01));
  ref_s->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(12));
  const auto loss = std::make_shared<reg::TukeyLoss>(0.1);  // ~3 sigma of the two clouds' 3 cm noise
  const reg::TransformationEstimationPointToPlane estimation(loss);
  const auto r = reg::RegistrationICP(*mov_s, *ref_s, 10.0, Eigen::Matrix4d::Identity(), estimation,
                                      reg::ICPConvergenceCriteria(1e-10, 1e-10, 100));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream(argv[3]) << r.transformation_ << "\n";
  std::cout << "open3d: " << s << " s, fitness " << r.fitness_ << ", inlier rmse " << r.inlier_rmse_ << "\n";
  return 0;
}
