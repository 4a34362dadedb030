#pragma once
// Reading and writing the KITTI odometry layout (see ../shared/reference/kitti.md):
//   sequences/NN/velodyne/%06d.bin, sequences/NN/calib.txt, sequences/NN/times.txt, poses/NN.txt
// Every reader throws sp::Error naming the file (and line) on malformed input.
#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

#include "common/point_cloud.hpp"
#include "common/pose.hpp"

namespace sp {

enum class BinFormat { xyzi, xyz };  // 16-byte KITTI points, or 12-byte xyz-only points

struct BinReadStats {
  std::size_t points_in_file = 0;
  std::size_t dropped_non_finite = 0;  // NaN / Inf coordinates or reflectance
};

// Reads a velodyne scan. Non-finite points are dropped and counted (warning logged); a size that is not a
// multiple of the point size is an error; an empty file gives an empty cloud and a warning.
PointCloud read_velodyne_bin(const std::string& path, BinFormat format = BinFormat::xyzi,
                             BinReadStats* stats = nullptr);
void write_velodyne_bin(const std::string& path, const PointCloud& cloud);

struct Calibration {
  // Projection matrices of the four cameras (3x4), identity-like zeros when absent.
  Eigen::Matrix<double, 3, 4> P[4];
  bool has_P[4] = {false, false, false, false};
  Pose Tr = Pose::Identity();  // velodyne -> camera 0
};

// Reads "P0: 12 numbers" .. "P3:", "Tr: 12 numbers". Tr is required and must be rigid.
Calibration read_calib(const std::string& path);
void write_calib(const std::string& path, const Calibration& calib);

std::vector<double> read_times(const std::string& path);
void write_times(const std::string& path, const std::vector<double>& times);

// Ground-truth / result files: 12 numbers a line (row-major 3x4). Rotations must be rigid within `tol`.
std::vector<Pose> read_poses(const std::string& path, double rigid_tol = 1e-3);
void write_poses(const std::string& path, const std::vector<Pose>& poses);

// Appends one devkit line per pose and flushes, so an interrupted run leaves a valid prefix.
class PoseFileWriter {
 public:
  explicit PoseFileWriter(const std::string& path);
  void write(const Pose& T);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

// sp_odom's NN_frames.txt: the original frame index of each pose line, one non-negative integer a line,
// strictly increasing.
std::vector<std::size_t> read_frame_indices(const std::string& path);

// Frame file name inside a velodyne directory: 000042.bin
std::string frame_file_name(std::size_t index);

}  // namespace sp
