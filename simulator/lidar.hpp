#pragma once
// The Velodyne HDL-64E model: beam directions (KITTI's layout), the ego-vehicle occlusion of the lowest
// beams, and the return model (noise, dropouts, reflectance from material and incidence, range fall-off).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/point_cloud.hpp"
#include "simulator/mesh.hpp"
#include "simulator/sim_config.hpp"

namespace sp {

class Hdl64Model {
 public:
  static constexpr int kLasers = 64;
  explicit Hdl64Model(const SensorConfig& config);

  int columns() const { return cfg_.columns; }
  double elevation(int laser) const { return elevation_[std::size_t(laser)]; }  // rad, laser 0 = top
  // Unit beam direction in the sensor frame (x forward, y left, z up); azimuth grows with the column
  // from the forward direction, as KITTI stores each ring.
  Eigen::Vector3f direction(int laser, int column, std::uint64_t ray_key) const;
  // Beams that end on the ego car's hood or trunk return nothing (KITTI's scans never show the car).
  bool hits_ego_vehicle(const Eigen::Vector3f& dir) const;

  struct Return {
    float range, intensity;
  };
  // Measurement of a surface hit at `range` with incidence cosine `cos_incidence`; nullopt when the
  // return is too weak or dropped.
  std::optional<Return> measure(int laser, float range, float cos_incidence, float albedo, Material material,
                                std::uint64_t ray_key) const;

  // Where the sensor reports a point that lies at p (sensor frame) on the beam of `laser`: its intrinsic
  // calibration errors, KITTI's common elevation artefact and this unit's per-laser offsets.
  Eigen::Vector3f reported(int laser, const Eigen::Vector3f& p) const;
  // Mixed pixels along one ring in firing order (`columns`: each point's column; `keys`: each point's ray
  // key): at a depth edge between neighbouring columns the far point is, with mixed_pixel_probability,
  // moved along its beam to a range in the middle half of the jump.
  void mix_depth_edges(PointCloud& ring, const std::vector<int>& columns, const std::vector<std::uint64_t>& keys) const;

  const SensorConfig& config() const { return cfg_; }

 private:
  SensorConfig cfg_;
  std::vector<double> elevation_, gain_;
  std::vector<float> height_error_;  // per laser (m), drawn from unit_seed
  double detection_threshold_;
};

}  // namespace sp
