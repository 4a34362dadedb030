#pragma once
// The whole LiDAR odometry, one scan at a time: feature extraction, a front-end (A-LOAM frame-to-frame,
// constant velocity, StickyPillars) that measures the motion, the motion gate that decides on it against
// the prediction and picks the map's guesses, and A-LOAM scan-to-map mapping for the refined pose T_w_curr
// (../shared/reference/aloam.md). Every front-end gets the same gate and the same map.
#include <cstddef>
#include <exception>
#include <memory>
#include <map>
#include <optional>
#include <string>

#include "common/pose.hpp"
#include "common/timing.hpp"
#include "common/work_share.hpp"
#include "mapping/laser_mapping.hpp"
#include "mapping/point_map.hpp"
#include "odometry/front_end.hpp"
#include "odometry/front_end_factory.hpp"
#include "pipeline/motion_gate.hpp"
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
  // The front-end's status as the odometry took it: tracked (also when the gate's prediction stood in),
  // few_correspondences or initialising; what it measured itself is gate.measured.
  FrontEndStatus front_end = FrontEndStatus::initialising;
  bool fallback = false;                // the gate's prediction stood in (held or refused)
  bool placed_by_prior = false;         // an ambiguous pair placed from the prediction
  GateRecord gate;                      // the motion gate's record of this frame
  // Scan-to-map quality (MappingResult): unobserved directions, matched fraction of the feature points.
  int degenerate_directions = 0;
  double observability = 0, fit_fraction = 0;
  bool poor_fit = false;
  // The gate's second guess (the prediction beside the front-end's motion): tried, and kept by the map.
  bool second_guess_tried = false, second_guess_kept = false;
  // The map decided among several guesses with the wider basin (uncertain), or after a poor fit (rescued).
  bool widened = false, rescued = false;
  bool any_side = false;  // the map matched every side (MappingResult::any_side)
  bool two_step = false;  // the map took the tilt and height from the ground (MappingResult::two_step)
  std::size_t map_points = 0;           // held by the map after this scan
  int warnings = 0;                     // warnings logged for this frame
  std::size_t sharp = 0, flat = 0, less_sharp = 0, less_flat = 0;
  // ms_features: A-LOAM's features, and beside them (PipelineConfig::threads) the front-end's preparation.
  double ms_features = 0, ms_front_end = 0, ms_mapping = 0;
};

// The frames' records summed (NN_summary.json): every count of the run comes from here.
struct RunTally {
  std::size_t frames = 0, warnings = 0, fallbacks = 0, ambiguous_placed = 0, geometry_degenerate = 0, poor_fits = 0;
  std::size_t second_guesses = 0, second_guesses_kept = 0, widened = 0, rescued = 0, any_side = 0;
  std::size_t two_step = 0;
  std::map<std::string, std::size_t> decisions, kept;  // GateDecision names; the map's kept guesses by name
  void add(const FrameResult& r);
};

struct PipelineTimings {
  StageStats features, front_end, mapping, total;
  StageStats map_gather, map_refine, map_insert;  // the parts of mapping (MappingResult::ms_*)
};

class OdometryPipeline {
 public:
  // Throws sp::Error for an unknown or unavailable front-end or an unusable feature config. frame_skip: the
  // frame delta between processed scans (sp_odom --skip): the gate's and the map's step time.
  explicit OdometryPipeline(const PipelineConfig& cfg, std::size_t frame_skip = 1);
  // With a front-end of the caller's own (another registration), under the same gate and map.
  OdometryPipeline(const PipelineConfig& cfg, std::unique_ptr<FrontEnd> front_end, std::size_t frame_skip = 1);
  ~OdometryPipeline();

  // The pose of `cloud`, the scan after the last one processed. With `next` (the scan the following call will
  // get, which the caller has already read) and threads > 1, that scan's own work (features, the front-end's
  // preparation and match) runs beside this scan's mapping (frame pipelining, as A-LOAM's odometry and mapping
  // nodes overlap): the same poses, in less time. Throws sp::Error when the following call gets another scan.
  FrameResult process(const PointCloud& cloud, const PointCloud* next = nullptr);

  std::size_t frames() const { return tally_.frames; }
  // Degenerate scans, front-end frames with few correspondences, and scans (after the first mapped one)
  // whose map neighbourhood was too small to match.
  std::size_t warnings() const { return tally_.warnings; }
  // Frames where the gate's prediction stood in for the front-end's motion (held or refused).
  std::size_t fallbacks() const { return tally_.fallbacks; }
  std::size_t ambiguous_placed() const { return tally_.ambiguous_placed; }  // GateDecision::placed_by_prior
  // Mapped scans with an unobserved direction (a tunnel), and scans that fit the map poorly (a sudden yaw).
  std::size_t geometry_degenerate() const { return tally_.geometry_degenerate; }
  std::size_t poor_fits() const { return tally_.poor_fits; }
  std::size_t second_guesses() const { return tally_.second_guesses; }
  std::size_t second_guesses_kept() const { return tally_.second_guesses_kept; }
  std::size_t widened() const { return tally_.widened; }  // frames refined with the wider basin (uncertain guess)
  std::size_t rescued() const { return tally_.rescued; }  // frames refined again after a poor fit
  // Frames refined again on every match: the same-side ones left a direction unobserved (MappingConfig::same_side).
  std::size_t any_side() const { return tally_.any_side; }
  // Frames whose last round took the tilt and height from the ground (MappingConfig::two_step_ground_deg).
  std::size_t two_step() const { return tally_.two_step; }
  const RunTally& tally() const { return tally_; }
  const MotionGate& gate() const { return gate_; }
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
  // A scan's work that needs neither the map nor the motion model: A-LOAM's features, the front-end's
  // preparation and its match (or its reset, for a degenerate scan); work_on has their order.
  struct ScanWork {
    ScanId id;
    PointCloud points;  // the scan, its elevation corrected (PipelineConfig::elevation_correction_deg)
    RingSplit rings;    // of points, split once for the features and the key-points (when split_rings_)
    Features features;
    bool degenerate = false;
    double ms_features = 0, ms_match = 0;
    std::exception_ptr failure;  // thrown by the work ahead; rethrown where the scan is processed
  };
  // beside_mapping: on the worker, sharing the features' loop with the main thread where the match does not
  // read them (nullptr: alone, on this thread).
  ScanWork work_on(const PointCloud& cloud, WorkShare* beside_mapping);
  ScanWork take_work(const PointCloud& cloud);  // worked ahead (checked to be this scan) or now
  // The front-end's measurement of a good scan and the gate's decision on it.
  MotionGate::Decision decide(const ScanWork& work, FrameResult& r);
  void map_scan(const ScanWork& work, MotionGate::Decision& decision, FrameResult& r);
  void predict_degenerate(const PointCloud& cloud, FrameResult& r);
  void warn(FrameResult& r, const std::string& message);

  PipelineConfig cfg_;
  std::unique_ptr<FrontEnd> front_end_;
  bool split_rings_ = true;  // needs_azimuth_split: fixed by the config and the front-end
  MotionGate gate_;
  LaserMapping mapping_;
  Pose T_wodom_last_ = Pose::Identity(), T_w_last_ = Pose::Identity();
  RunTally tally_;
  std::size_t mapped_frames_ = 0;  // scans added to the map
  std::optional<PointMap> kept_map_;  // keep_map()
  std::optional<ScanWork> ahead_;  // the next scan's work, done beside this one's mapping
  std::unique_ptr<Worker> worker_;  // the thread that does it (started with the first scan worked ahead)
  WorkShare share_;                 // the loops of that work the main thread takes part in once it has mapped
  PipelineTimings timings_;
};

}  // namespace sp
