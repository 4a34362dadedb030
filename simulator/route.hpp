#pragma once
// The route the simulated car drives: a road centre line (the ego lane, on the road surface) sampled every
// metre, and the LiDAR pose of every frame. Either procedural (a street grid or a road of straights and
// arcs, with a speed profile, stops and grades) or taken from a KITTI ground-truth pose file, so that a
// synthetic sequence moves exactly like a real one.
#include <cstdint>
#include <vector>

#include "common/pose.hpp"
#include "simulator/sim_config.hpp"

namespace sp {

struct PathSample {
  double s = 0;              // arc length (m); negative before the first frame
  Eigen::Vector3d ground;    // ego lane centre on the road surface
  Eigen::Vector3d tangent;   // unit, driving direction
  Eigen::Vector3d left;      // unit, road-plane lateral (left of the driving direction)
  Eigen::Vector3d up;        // unit, road normal
  double curvature = 0;      // 1/m, positive to the left
};

class RoadPath {
 public:
  RoadPath() = default;
  RoadPath(std::vector<PathSample> samples, double spacing);
  const std::vector<PathSample>& samples() const { return samples_; }
  double spacing() const { return spacing_; }
  double s_begin() const { return samples_.front().s; }
  double s_end() const { return samples_.back().s; }
  PathSample at(double s) const;  // interpolated, clamped to the ends

 private:
  std::vector<PathSample> samples_;
  double spacing_ = 1.0;
};

struct Route {
  RoadPath path;
  std::vector<Pose> T_w_lidar;      // one per frame (world = road frame, not yet relative to frame 0)
  std::vector<double> times;        // s
  std::vector<double> s_of_frame;   // arc length of the ego car at each frame
  std::vector<double> intersections;  // arc lengths of grid crossings (cross streets open the facades)
};

Route make_procedural_route(const RouteConfig& route, const WorldConfig& world, const SensorConfig& sensor,
                            int frames, std::uint64_t seed);

// The poses with every step's climb in the vehicle frame (LiDAR z over the step's length in x-y) held to
// max_climb_deg: the excess height is removed, from that step on; rotations are kept. `removed_m`, when
// given, receives the height removed and `steps` the number of steps held.
struct ClimbLimit {
  int steps = 0;
  double removed_m = 0;
};
std::vector<Pose> limit_climb(const std::vector<Pose>& T_w_lidar, double max_climb_deg, ClimbLimit* report = nullptr);

// LiDAR poses of a KITTI trajectory (already converted with Tr^-1 P Tr); the road is laid under them.
Route route_from_lidar_poses(const std::vector<Pose>& T_w_lidar, const SensorConfig& sensor);

// Sensor pose of a car standing on the road at `sample`, yawed by `heading_offset` (pi: oncoming).
Pose vehicle_pose_on_road(const PathSample& sample, double lateral, double heading_offset);

}  // namespace sp
