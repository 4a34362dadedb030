#pragma once
// Every setting of the odometry pipeline (sp_odom's YAML, configs/aloam.yaml and configs/stickypillars.yaml).
#include <string>

#include "common/config.hpp"
#include "mapping/laser_mapping.hpp"
#include "odometry/feature_extraction.hpp"
#include "odometry/laser_odometry.hpp"
#include "odometry/stickypillars_front_end.hpp"
#include "pipeline/gating.hpp"

namespace sp {

struct PipelineConfig {
  std::string frontend = "stickypillars";  // stickypillars | loam (A-LOAM frame-to-frame) | cv
  // A scan with fewer feature points (less-sharp + less-flat) is degenerate: its pose is the
  // constant-velocity prediction (last refined motion), it is neither matched nor mapped, and a warning
  // is counted.
  int min_feature_points = 100;
  // Beyond A-LOAM: KITTI's elevation artefact undone before anything reads the scan (data/elevation_correction.hpp;
  // IMLS-SLAM's and KISS-ICP's 0.205 deg, which the simulator's sensor reproduces). 0 for a sensor without it.
  double elevation_correction_deg = 0.205;
  // 2: the front-end's preparation (StickyPillars: key-points and pillars) runs beside feature extraction, on
  // a second core; 1: one after the other (the same poses).
  int threads = 2;
  // The constant-velocity prior gates the front-end (its prediction gap, the kinematic gate) once this many
  // motions were refined: the first motion is the front-end's alone, with nothing to check it against, and
  // a wrong one would otherwise hold every later, right motion off as disagreeing with it. 1: the prior
  // gates from the first motion on. Evidence: docs/frontend_settings.md#prior_known_after.
  int prior_known_after = 2;
  FeatureConfig features;
  LaserOdometryConfig odometry;
  MappingConfig mapping;
  HypothesisConfig hypotheses;  // which guesses the map decides among (pipeline/gating.hpp)
  // With frontend stickypillars; its mapping_plane_leaf (delta 1), mapping_plane_leaf_skipping (deltas 2 to
  // mapping_far_skip - 1) or mapping_plane_leaf_far_skipping (from mapping_far_skip on) replaces
  // mapping.plane_leaf (the paper's setting), its mapping_rounds_per_skip adds rounds at frame deltas > 1
  // and its second_guess* set the gating's second guess (pipeline/front_end_factory.hpp).
  StickyPillarsFrontEndConfig stickypillars;

  template <class V>
  void visit(V& v) {
    v("frontend", frontend);
    v("min_feature_points", min_feature_points, {0, 10000000});
    v("elevation_correction_deg", elevation_correction_deg, {-2, 2});
    v("threads", threads, {1, 2});
    v("prior_known_after", prior_known_after, {1, 1000});
    v.section("features", features);
    v.section("odometry", odometry);
    v.section("mapping", mapping);
    v.section("hypotheses", hypotheses);
    v.section("stickypillars", stickypillars);
  }
};

}  // namespace sp
