#pragma once
// The KITTI-format LiDAR simulator: a route, the world around it, an HDL-64E, and the writer of
// sequences/NN/{velodyne/*.bin, calib.txt, times.txt} and poses/NN.txt in KITTI's conventions.
#include <memory>
#include <string>

#include "common/point_cloud.hpp"
#include "data/kitti_io.hpp"
#include "simulator/lidar.hpp"
#include "simulator/raycaster.hpp"
#include "simulator/route.hpp"
#include "simulator/world.hpp"

namespace sp {

// Loads a simulator config: defaults, then the profile's and the realism level's presets (the CLI's
// names win over the file's), then the file's explicit keys. An empty path gives the defaults of `profile`.
SimulatorConfig load_simulator_config(const std::string& path, const std::string& profile_override = "",
                                      const std::string& realism_override = "");

// The simulator's own KITTI-like calibration (velodyne -> camera 0 with a small mounting rotation).
Calibration simulator_calibration();

// The route along a KITTI camera trajectory (P_cam, converted to the LiDAR's with Tr), its climbs limited to
// config.route.pose_max_climb_deg (what was held reported in *held): the route of `sp_simulate --poses`.
Route route_along_camera_poses(const std::vector<Pose>& P_cam, const Pose& Tr, const SimulatorConfig& config,
                               ClimbLimit* held = nullptr);

// Renders scans of one route and world. Scans are deterministic in (config, seed, frame).
class ScanSimulator {
 public:
  ScanSimulator(const SimulatorConfig& config, Route route, World world);
  // Builds route and world from the config (procedural route).
  static std::unique_ptr<ScanSimulator> procedural(const SimulatorConfig& config);
  // Builds the world along a given route (route_along_camera_poses: a real trajectory).
  static std::unique_ptr<ScanSimulator> along(const SimulatorConfig& config, Route route);

  std::size_t frames() const { return route_.T_w_lidar.size(); }
  const Route& route() const { return route_; }
  const World& world() const { return world_; }
  const Hdl64Model& sensor() const { return sensor_; }

  // The scan of frame i in the sensor frame at the frame's time, ring by ring (top laser first).
  PointCloud render(std::size_t frame);

 private:
  Pose sensor_pose_at(std::size_t frame, double fraction) const;
  SimulatorConfig cfg_;
  Route route_;
  World world_;
  Hdl64Model sensor_;
  RayCaster caster_;
  std::vector<int> instances_;
};

struct SequenceRequest {
  std::string output_root;
  std::string sequence = "00";
  SimulatorConfig config;
  std::string poses_file;   // KITTI camera-frame poses to drive the car (empty: procedural route)
  std::string calib_file;   // Tr for converting poses_file (empty: the simulator's calibration)
  bool progress = true;
  bool scans = true;        // false: the trajectory files only (poses/, truth/, calib.txt, times.txt); scans
                            // already there are kept
};

struct SequenceResult {
  std::string sequence_dir;
  std::size_t frames = 0;
  std::size_t points = 0;
  std::size_t triangles = 0;
  double route_length_m = 0;
  double seconds_world = 0, seconds_scans = 0;
};

// Writes the whole sequence (scans as they are produced) and its effective config.
SequenceResult simulate_sequence(const SequenceRequest& request);

}  // namespace sp
