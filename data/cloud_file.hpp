#pragma once
// Point-cloud files for viewers and other tools (CloudCompare, pcl_viewer, Open3D): sp_odom's saved map and
// scans. PCD (binary) and PLY (binary) through PCL's writers, fields x y z intensity. PCL stays inside
// cloud_file.cpp.
#include <string>

#include "common/point_cloud.hpp"

namespace sp {

enum class CloudFormat { pcd, ply };

// The format of a file name by its extension (.pcd or .ply, any case); sp::Error naming the file otherwise.
CloudFormat cloud_format_of(const std::string& path);

// Writes `cloud` to `path` by its extension. The file is written beside (path + ".partial") and renamed
// into place, so that `path` is either absent, the previous complete file or the new complete file, never
// a torn one (an interrupted run). Throws sp::Error naming the file when it cannot be written.
void write_cloud(const std::string& path, const PointCloud& cloud);

// Reads a PCD or PLY file with at least x y z (intensity 0 where the file has none); sp::Error naming the
// file when it is missing or unreadable.
PointCloud read_cloud(const std::string& path);

}  // namespace sp
