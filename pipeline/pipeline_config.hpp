#pragma once
// Every setting of the odometry pipeline (sp_odom's YAML, configs/aloam.yaml and configs/stickypillars.yaml).
#include <string>

#include "common/config.hpp"
#include "data/elevation_correction.hpp"
#include "mapping/laser_mapping.hpp"
#include "odometry/feature_extraction.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/stickypillars_front_end.hpp"
#include "pipeline/motion_gate.hpp"

namespace sp {

struct PipelineConfig {
  std::string frontend = "stickypillars";  // stickypillars | loam (A-LOAM frame-to-frame) | cv
  // A scan with fewer feature points (less-sharp + less-flat) is degenerate: its pose is the
  // constant-velocity prediction (last refined motion), it is neither matched nor mapped, and a warning
  // is counted.
  int min_feature_points = 100;
  // Beyond A-LOAM: KITTI's elevation artefact undone before anything reads the scan (data/elevation_correction.hpp;
  // IMLS-SLAM's and KISS-ICP's 0.205 deg, which the simulator's sensor reproduces). 0 for a sensor without it.
  double elevation_correction_deg = kKittiElevationCorrectionDeg;
  // 2: the next scan's own work (features, the front-end's preparation and match) on a second core beside
  // this scan's mapping, which then helps with the features' rings (frame pipelining); the front-end's
  // preparation beside feature extraction; 1: one after the other (the same poses).
  int threads = 2;
  FeatureConfig features;
  LaserOdometryConfig odometry;
  MappingConfig mapping;
  MotionGateConfig gate;        // every decision against the prediction (pipeline/motion_gate.hpp)
  HypothesisConfig hypotheses;  // which guesses the map decides among when the gate widens a frame
  StickyPillarsFrontEndConfig stickypillars;  // with frontend stickypillars: its weights and matcher

  template <class V>
  void visit(V& v) {
    v("frontend", frontend);
    v("min_feature_points", min_feature_points, {0, 10000000});
    v("elevation_correction_deg", elevation_correction_deg, {-kMaxElevationCorrectionDeg, kMaxElevationCorrectionDeg});
    v("threads", threads, {1, 2});
    v.moved("prior_known_after", "the motion gate trusts a motion once it was checked against a refined one");
    v.section("features", features);
    v.section("odometry", odometry);
    v.section("mapping", mapping);
    v.section("gate", gate);
    v.section("hypotheses", hypotheses);
    v.section("stickypillars", stickypillars);
  }
};

}  // namespace sp
