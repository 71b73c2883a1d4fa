// PCL's point-to-plane ICP with an 80 % trimmed correspondence rejector on the same subsamples as
// pitlab (1 % of the moving cloud but at least 100,000 points, 3 times that of the reference): pcl_icp REF.ply MOV.ply OUT.txt.
// Prints the wall time; writes ref_from_mov as a 4 x 4 matrix.
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/random_sample.h>
#include <pcl/io/ply_io.h>
#include <pcl/registration/correspondence_rejection_trimmed.h>
#include <pcl/registration/icp.h>

#include <chrono>
#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: pcl_icp REF.ply MOV.ply OUT.txt\n";
    return 2;
  }
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr ref(new Cloud), mov(new Cloud);
  if (pcl::io::loadPLYFile(argv[1], *ref) < 0 || pcl::io::loadPLYFile(argv[2], *mov) < 0) return 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto sample = [](const Cloud::Ptr& in, double fraction) {
    Cloud::Ptr out(new Cloud);
    pcl::RandomSample<pcl::PointXYZ> rs;
    rs.setInputCloud(in);
    rs.setSample(static_cast<unsigned>(std::min<double>(in->size(), std::max(100000.0 * fraction / 0.01, fraction * in->size()))));
    rs.setSeed(1);
    rs.filter(*out);
    return out;
  };
  const Cloud::Ptr ref_s = sample(ref, 0.03), mov_s = sample(mov, 0.01);
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(ref_s);
  ne.setKSearch(12);
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr target(new pcl::PointCloud<pcl::PointNormal>), source(new pcl::PointCloud<pcl::PointNormal>);
  pcl::concatenateFields(*ref_s, normals, *target);
  pcl::copyPointCloud(*mov_s, *source);
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  icp.setInputSource(source);
  icp.setInputTarget(target);
  icp.setMaxCorrespondenceDistance(10.0);  // the misregistration moves corners by up to ~6 m
  icp.setMaximumIterations(100);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-10);
  pcl::registration::CorrespondenceRejectorTrimmed::Ptr trim(new pcl::registration::CorrespondenceRejectorTrimmed);
  trim->setOverlapRatio(0.8f);
  icp.addCorrespondenceRejector(trim);
  pcl::PointCloud<pcl::PointNormal> aligned;
  icp.align(aligned);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream(argv[3]) << icp.getFinalTransformation().cast<double>() << "\n";
  std::cout << "pcl: " << s << " s, converged " << icp.hasConverged() << "\n";
  return 0;
}
