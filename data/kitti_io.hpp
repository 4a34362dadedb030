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

// Trajectory file formats: the KITTI devkit's (12 numbers a line, row-major 3x4, one line a frame) and
// TUM's (`t tx ty tz qx qy qz qw`, t in seconds; evo and most SLAM tools read it; `#` lines are comments).
enum class PoseFormat { kitti, tum };
// "kitti" or "tum"; sp::Error naming the value otherwise.
PoseFormat pose_format_from_name(const std::string& name);
const char* to_string(PoseFormat format);
// By the first line that is neither blank nor a comment: 12 numbers are KITTI's, 8 TUM's; sp::Error naming
// the file and line otherwise (or when the file has no pose at all).
PoseFormat detect_pose_format(const std::string& path);

struct StampedPoses {
  std::vector<double> times;  // s, one per pose
  std::vector<Pose> poses;
};
// A TUM file; each quaternion must have unit norm within `rigid_tol` (it is then normalised).
StampedPoses read_tum_poses(const std::string& path, double rigid_tol = 1e-3);
// One TUM line (no newline).
std::string format_tum_pose(double time, const Pose& T);

// Appends one line per pose (KITTI or TUM) and flushes, so an interrupted run leaves a valid prefix.
class PoseFileWriter {
 public:
  explicit PoseFileWriter(const std::string& path, PoseFormat format = PoseFormat::kitti);
  // `time` (s) is written by the TUM format only.
  void write(const Pose& T, double time = 0.0);
  const std::string& path() const { return path_; }
  PoseFormat format() const { return format_; }

 private:
  std::string path_;
  PoseFormat format_;
  std::ofstream out_;
};

// sp_odom's NN_frames.txt: the original frame index of each pose line, one non-negative integer a line,
// strictly increasing.
std::vector<std::size_t> read_frame_indices(const std::string& path);

// Frame file name inside a velodyne directory: 000042.bin
std::string frame_file_name(std::size_t index);

}  // namespace sp
