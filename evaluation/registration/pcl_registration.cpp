// The PCL baselines of the registration benchmark. PCL's heavy headers stay in this file.
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>

#include "common/error.hpp"
#include "evaluation/registration/registration_method.hpp"

namespace sp {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using NormalCloud = pcl::PointCloud<pcl::PointNormal>;

Cloud::Ptr downsample(const PointCloud& in, const BaselineConfig& cfg) {
  Cloud::Ptr raw(new Cloud);
  raw->reserve(in.size());
  const double r2 = cfg.max_range * cfg.max_range;
  for (const auto& p : in)
    if (double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z <= r2) raw->push_back({p.x, p.y, p.z});
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(float(cfg.voxel_size), float(cfg.voxel_size), float(cfg.voxel_size));
  grid.setInputCloud(raw);
  grid.filter(*out);
  return out;
}

NormalCloud::Ptr with_normals(const Cloud::Ptr& in, int k) {
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(in);
  ne.setKSearch(k);
  ne.compute(normals);
  NormalCloud::Ptr out(new NormalCloud);
  pcl::concatenateFields(*in, normals, *out);
  // Drop points whose normal could not be estimated (NaN), PCL's ICP would propagate them.
  NormalCloud::Ptr clean(new NormalCloud);
  for (const auto& p : *out)
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z)) clean->push_back(p);
  return clean;
}

Pose to_pose(const Eigen::Matrix4f& M) {
  Pose T = Pose::Identity();
  T.matrix() = M.cast<double>();
  T.linear() = nearest_rotation(T.linear());
  return T;
}

// Template over PCL's registration classes: input source = target scan, input target = source scan, so
// that the final transformation maps target points into the source frame.
template <class Reg, class C>
RegistrationOutput run(Reg& reg, const typename C::Ptr& source, const typename C::Ptr& target, const Pose& guess) {
  RegistrationOutput out;
  if (source->size() < 10 || target->size() < 10) return out;
  reg.setInputSource(target);
  reg.setInputTarget(source);
  C aligned;
  reg.align(aligned, guess.matrix().cast<float>());
  const Eigen::Matrix4f M = reg.getFinalTransformation();
  if (!M.allFinite()) return out;
  // The library's own convergence flag is not trusted (NDT reports convergence when diverged): the
  // benchmark judges every pose against ground truth.
  out.ok = true;
  out.T_source_target = to_pose(M);
  return out;
}

class PclMethod : public RegistrationMethod {
 public:
  PclMethod(std::string name, const BaselineConfig& cfg) : name_(std::move(name)), cfg_(cfg) {}
  std::string name() const override { return name_; }
  std::string label() const override {
    if (name_ == "icp_p2p") return "ICP point-to-point (PCL)";
    if (name_ == "icp_p2plane") return "ICP point-to-plane (PCL)";
    if (name_ == "gicp") return "GICP (PCL)";
    return "NDT (PCL)";
  }
  RegistrationOutput align(const PointCloud& source_scan, const PointCloud& target_scan) override {
    return align_from(source_scan, target_scan, Pose::Identity());
  }
  RegistrationOutput align_from(const PointCloud& source_scan, const PointCloud& target_scan, const Pose& guess) {
    const Cloud::Ptr source = downsample(source_scan, cfg_), target = downsample(target_scan, cfg_);
    if (name_ == "icp_p2p") {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      configure(icp);
      return run<decltype(icp), Cloud>(icp, source, target, guess);
    }
    if (name_ == "icp_p2plane") {
      pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
      configure(icp);
      return run<decltype(icp), NormalCloud>(icp, with_normals(source, cfg_.normal_neighbours),
                                             with_normals(target, cfg_.normal_neighbours), guess);
    }
    if (name_ == "gicp") {
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      configure(gicp);
      gicp.setCorrespondenceRandomness(cfg_.normal_neighbours);
      return run<decltype(gicp), Cloud>(gicp, source, target, guess);
    }
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    ndt.setResolution(float(cfg_.ndt_resolution));
    ndt.setStepSize(cfg_.ndt_step);
    ndt.setTransformationEpsilon(cfg_.ndt_epsilon);
    ndt.setMaximumIterations(cfg_.max_iterations);
    return run<decltype(ndt), Cloud>(ndt, source, target, guess);
  }

 private:
  template <class Reg>
  void configure(Reg& reg) const {
    reg.setMaxCorrespondenceDistance(cfg_.max_correspondence);
    reg.setMaximumIterations(cfg_.max_iterations);
    reg.setTransformationEpsilon(cfg_.transformation_epsilon);
    reg.setEuclideanFitnessEpsilon(1e-8);
  }
  std::string name_;
  BaselineConfig cfg_;
};

}  // namespace

std::unique_ptr<RegistrationMethod> make_pcl_method(const std::string& name, const BaselineConfig& cfg) {
  return std::make_unique<PclMethod>(name, cfg);
}

RegistrationOutput pcl_align(const std::string& name, const BaselineConfig& cfg, const PointCloud& source,
                             const PointCloud& target, const Pose& guess) {
  if (name != "icp_p2p" && name != "icp_p2plane" && name != "gicp" && name != "ndt")
    throw Error("unknown PCL registration method '" + name + "' (expected icp_p2p, icp_p2plane, gicp or ndt)");
  return PclMethod(name, cfg).align_from(source, target, guess);
}

}  // namespace sp
