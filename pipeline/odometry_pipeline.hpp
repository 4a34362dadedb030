#pragma once
// The whole LiDAR odometry, one scan at a time: feature extraction, a front-end (A-LOAM frame-to-frame,
// constant velocity, StickyPillars) for the odometry pose from the motion model's prior, the gating policy's
// guesses, and A-LOAM scan-to-map mapping for the refined pose T_w_curr (../shared/reference/aloam.md).
#include <cstddef>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "common/pose.hpp"
#include "common/timing.hpp"
#include "mapping/laser_mapping.hpp"
#include "mapping/point_map.hpp"
#include "odometry/front_end.hpp"
#include "pipeline/front_end_factory.hpp"
#include "pipeline/gating.hpp"
#include "pipeline/motion_model.hpp"
#include "pipeline/pipeline_config.hpp"

namespace sp {

class Worker;  // common/worker.hpp

// Whether a scan is split into rings by azimuth: for A-LOAM's features with ring_method azimuth, and for a
// front-end that reads the rings; otherwise the split (1.4 % of a frame) would go unused.
bool needs_azimuth_split(const FeatureConfig& features, const FrontEnd& front_end);

struct FrameResult {
  Pose T_w_curr = Pose::Identity();     // refined (mapping) pose, world = first scan's frame
  Pose T_wodom_curr = Pose::Identity(); // front-end (odometry) pose
  bool degenerate = false;
  bool mapped = false;                  // matched against the map
  FrontEndStatus front_end = FrontEndStatus::initialising;
  bool fallback = false;                // the front-end used its fallback (counted in fallbacks())
  bool placed_by_prior = false;         // an ambiguous pair placed from the prediction (ambiguous_placed())
  // Scan-to-map quality (MappingResult): unobserved directions, matched fraction of the feature points.
  int degenerate_directions = 0;
  double observability = 0, fit_fraction = 0;
  bool poor_fit = false;
  // StickyPillars' second guess (StickyPillarsFrontEndConfig::second_guess): tried, and kept by the map.
  bool second_guess_tried = false, second_guess_kept = false;
  // The map decided among several guesses with the wider basin (uncertain), or after a poor fit (rescued).
  bool widened = false, rescued = false;
  std::size_t map_points = 0;           // held by the map after this scan
  std::size_t sharp = 0, flat = 0, less_sharp = 0, less_flat = 0;
  // ms_features: A-LOAM's features, and beside them (PipelineConfig::threads) the front-end's preparation.
  double ms_features = 0, ms_front_end = 0, ms_mapping = 0;
};

struct PipelineTimings {
  StageStats features, front_end, mapping, total;
  StageStats map_gather, map_refine, map_insert;  // the parts of mapping (MappingResult::ms_*)
};

class OdometryPipeline {
 public:
  // Throws sp::Error for an unknown or unavailable front-end or an unusable feature config. frame_skip: the
  // frame delta between processed scans (sp_odom --skip; StickyPillars maps with more rounds when > 1).
  explicit OdometryPipeline(const PipelineConfig& cfg, std::size_t frame_skip = 1);
  // With a front-end of the caller's own (setup from make_front_end, its front_end replaced), for pipelines
  // that embed another registration.
  OdometryPipeline(const PipelineConfig& cfg, FrontEndSetup setup);
  ~OdometryPipeline();

  // The pose of `cloud`, the scan after the last one processed. With `next` (the scan the following call will
  // get, which the caller has already read) and threads > 1, that scan's own work (features, the front-end's
  // preparation and match) runs beside this scan's mapping (frame pipelining, as A-LOAM's odometry and mapping
  // nodes overlap): the same poses, in less time. Throws sp::Error when the following call gets another scan.
  FrameResult process(const PointCloud& cloud, const PointCloud* next = nullptr);

  std::size_t frames() const { return frames_; }
  // Degenerate scans, front-end frames with few correspondences, and scans (after the first mapped one)
  // whose map neighbourhood was too small to match.
  std::size_t warnings() const { return warnings_; }
  // Frames where the front-end's own estimate was refused and its fallback's used (StickyPillars).
  std::size_t fallbacks() const { return fallbacks_; }
  std::size_t ambiguous_placed() const { return ambiguous_placed_; }  // FrontEndResult::placed_by_prior
  // Mapped scans with an unobserved direction (a tunnel), and scans that fit the map poorly (a sudden yaw).
  std::size_t geometry_degenerate() const { return geometry_degenerate_; }
  std::size_t poor_fits() const { return poor_fits_; }
  std::size_t second_guesses() const { return second_guesses_; }
  std::size_t second_guesses_kept() const { return second_guesses_kept_; }
  std::size_t widened() const { return widened_; }  // frames refined with the wider basin (uncertain guess)
  std::size_t rescued() const { return rescued_; }  // frames refined again after a poor fit
  const PipelineTimings& timings() const { return timings_; }
  const FrontEnd& front_end() const { return *front_end_; }
  const LaserMapping& mapping() const { return mapping_; }
  // From now on every processed scan's mapped points (its edge and plane features at its refined pose)
  // are also kept in a map of the whole run, one point a `leaf` voxel (sp_odom --save-map). Throws
  // sp::Error for leaf <= 0.
  void keep_map(double leaf);
  // That map (world frame of T_w_curr), or nullptr without keep_map.
  const PointMap* kept_map() const { return kept_map_ ? &*kept_map_ : nullptr; }

 private:
  // A scan's identity, checked when it was worked ahead: its size and first and last points.
  struct ScanId {
    std::size_t size = 0;
    PointXYZI first{}, last{};
    static ScanId of(const PointCloud& cloud);
    bool operator==(const ScanId& o) const;
  };
  // A scan's work that needs neither the map nor the motion model: A-LOAM's features, beside them the
  // front-end's preparation (PipelineConfig::threads), then its match (or its reset, for a degenerate scan).
  struct ScanWork {
    ScanId id;
    PointCloud points;  // the scan, its elevation corrected (PipelineConfig::elevation_correction_deg)
    RingSplit rings;    // of points, split once for the features and the key-points (when split_rings_)
    Features features;
    bool degenerate = false;
    double ms_features = 0, ms_match = 0;
    std::exception_ptr failure;  // thrown by the work ahead; rethrown where the scan is processed
  };
  ScanWork work_on(const PointCloud& cloud);
  void warn(const std::string& message);

  PipelineConfig cfg_;
  std::unique_ptr<FrontEnd> front_end_;
  bool split_rings_ = true;  // needs_azimuth_split: fixed by the config and the front-end
  GatingPolicy gating_;
  LaserMapping mapping_;
  MotionModel motion_;
  Pose T_wodom_last_ = Pose::Identity(), T_w_last_ = Pose::Identity();
  std::size_t frames_ = 0, warnings_ = 0, fallbacks_ = 0, geometry_degenerate_ = 0, poor_fits_ = 0;
  std::size_t second_guesses_ = 0, second_guesses_kept_ = 0, widened_ = 0, rescued_ = 0, ambiguous_placed_ = 0;
  bool last_poor_fit_ = false;  // the last mapped scan fit poorly: the next guess is uncertain
  // The last refined motion is one the kinematic gate may hold the front-end to: that scan was tracked by
  // the front-end, or its pose disagreed with a trusted prediction that stood in (or it found the scans
  // ambiguous along the road), and it fit the map. After the front-end found no pose for another reason
  // (the matcher refused), a degenerate scan or a poor fit the motion may be wrong (a scan after a
  // featureless one), and the gate waits for the front-end's next accepted pose.
  bool motion_trusted_ = false;
  std::size_t mapped_frames_ = 0;  // scans added to the map
  std::optional<PointMap> kept_map_;  // keep_map()
  std::optional<ScanWork> ahead_;  // the next scan's work, done beside this one's mapping
  std::unique_ptr<Worker> worker_;  // the thread that does it (started with the first scan worked ahead)
  PipelineTimings timings_;
};

}  // namespace sp
