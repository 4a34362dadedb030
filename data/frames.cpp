#include "data/frames.hpp"

namespace sp {

std::vector<Pose> lidar_poses_from_camera(const std::vector<Pose>& P_cam, const Pose& Tr) {
  std::vector<Pose> out;
  out.reserve(P_cam.size());
  for (const auto& P : P_cam) out.push_back(lidar_pose_from_camera(P, Tr));
  return out;
}

std::vector<Pose> camera_poses_from_lidar(const std::vector<Pose>& T_velo, const Pose& Tr) {
  std::vector<Pose> out;
  out.reserve(T_velo.size());
  for (const auto& T : T_velo) out.push_back(camera_pose_from_lidar(T, Tr));
  return out;
}

}  // namespace sp
