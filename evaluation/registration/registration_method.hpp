#pragma once
// Pairwise registration methods behind one interface, for the registration benchmark (the paper's
// Table 1): PCL's ICP point-to-point, ICP point-to-plane, GICP and NDT as the classical baselines, the
// A-LOAM frame-to-frame step, and StickyPillars (the learned matcher alone: matches + robust SVD, no ICP).
// Every method starts from identity.
#include <memory>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"
#include "data/elevation_correction.hpp"
#include "odometry/feature_extraction.hpp"
#include "matcher/matcher_config.hpp"
#include "odometry/laser_odometry.hpp"

namespace sp {

// Settings a fair user would pick for the PCL baselines on HDL-64 scans (../shared/reference/peers.md).
struct BaselineConfig {
  double voxel_size = 0.5;          // m, input downsampling of source and target
  double max_range = 80.0;          // m, points farther away are dropped before downsampling
  double max_correspondence = 2.0;  // m
  int max_iterations = 50;
  double transformation_epsilon = 1e-6;
  int normal_neighbours = 20;       // point-to-plane normals and GICP covariances
  double ndt_resolution = 3.0;      // m (1 m diverges from identity at a few metres of motion)
  double ndt_step = 0.5;
  double ndt_epsilon = 1e-4;        // compared with the squared step in PCL >= 1.12

  template <class V>
  void visit(V& v) {
    v("voxel_size", voxel_size, {0.01, 10});
    v("max_range", max_range, {1, 1000});
    v("max_correspondence", max_correspondence, {0.01, 100});
    v("max_iterations", max_iterations, {1, 10000});
    v("transformation_epsilon", transformation_epsilon, {0, 1});
    v("normal_neighbours", normal_neighbours, {3, 200});
    v("ndt_resolution", ndt_resolution, {0.1, 50});
    v("ndt_step", ndt_step, {0.001, 10});
    v("ndt_epsilon", ndt_epsilon, {0, 1});
  }
};

struct RegistrationMethodsConfig {
  BaselineConfig pcl;
  FeatureConfig features;
  // A-LOAM's 2 association rounds assume a constant-velocity prediction; a pair registered from identity
  // gets 8, so that the benchmark measures its registration rather than its start-up.
  LaserOdometryConfig loam = [] {
    LaserOdometryConfig c;
    c.association_rounds = 8;
    return c;
  }();
  MatcherConfig matcher;
  std::string stickypillars_weights;  // empty: the shipped models/stickypillars.safetensors
  // Every method registers the scans with KITTI's elevation artefact undone first (data/elevation_correction.hpp),
  // as sp_odom and KISS-ICP read them: uncorrected, two scans' ground bends down by range x 0.0036 about
  // two different centres, and a pair's roll and pitch take up about 0.01 deg a metre between them.
  double elevation_correction_deg = kKittiElevationCorrectionDeg;

  template <class V>
  void visit(V& v) {
    v("elevation_correction_deg", elevation_correction_deg, {-kMaxElevationCorrectionDeg, kMaxElevationCorrectionDeg});
    v.section("pcl", pcl);
    v.section("features", features);
    v.section("loam", loam);
    v.section("matcher", matcher);
    v("stickypillars_weights", stickypillars_weights);
  }
};

struct RegistrationOutput {
  bool ok = false;                     // false: the method gave no pose
  Pose T_source_target = Pose::Identity();  // maps target points into the source frame
};

class RegistrationMethod {
 public:
  virtual ~RegistrationMethod() = default;
  virtual std::string name() const = 0;   // id used on the command line
  virtual std::string label() const = 0;  // row label in the table
  virtual RegistrationOutput align(const PointCloud& source, const PointCloud& target) = 0;
};

// Names: icp_p2p, icp_p2plane, gicp, ndt, loam, stickypillars (needs a weight file). Throws sp::Error on an
// unknown name or when StickyPillars has no weights.
std::unique_ptr<RegistrationMethod> make_registration_method(const std::string& name, const RegistrationMethodsConfig& cfg);
const std::vector<std::string>& registration_method_names();

// PCL baselines (pcl_registration.cpp, the only file with PCL headers).
std::unique_ptr<RegistrationMethod> make_pcl_method(const std::string& name, const BaselineConfig& cfg);
// One PCL registration from an initial guess of T_source_target (the pseudo ground truth refines chained
// odometry this way). Throws sp::Error on an unknown name.
RegistrationOutput pcl_align(const std::string& name, const BaselineConfig& cfg, const PointCloud& source,
                             const PointCloud& target, const Pose& guess);

}  // namespace sp
