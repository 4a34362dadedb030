#pragma once
// Camera-frame ground truth <-> LiDAR-frame poses (../shared/reference/kitti.md):
//   T_velo_i = Tr^-1 * P_i * Tr      and back      P_i = Tr * T_velo_i * Tr^-1
// with Tr mapping velodyne coordinates into camera-0 coordinates.
#include <vector>

#include "common/pose.hpp"

namespace sp {

inline Pose lidar_pose_from_camera(const Pose& P_cam, const Pose& Tr) { return Tr.inverse() * P_cam * Tr; }
inline Pose camera_pose_from_lidar(const Pose& T_velo, const Pose& Tr) { return Tr * T_velo * Tr.inverse(); }

std::vector<Pose> lidar_poses_from_camera(const std::vector<Pose>& P_cam, const Pose& Tr);
std::vector<Pose> camera_poses_from_lidar(const std::vector<Pose>& T_velo, const Pose& Tr);

// Relative pose that maps points of frame j into frame i: T_i^-1 * T_j.
inline Pose relative_pose(const Pose& T_w_i, const Pose& T_w_j) { return T_w_i.inverse() * T_w_j; }

}  // namespace sp
