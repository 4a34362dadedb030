#include "data/sequence.hpp"

#include <algorithm>
#include <filesystem>

#include "common/error.hpp"
#include "common/log.hpp"
#include "data/frames.hpp"

namespace sp {
namespace fs = std::filesystem;

KittiSequence::KittiSequence(std::string root, std::string id, BinFormat format, PoseSource source)
    : root_(std::move(root)), id_(std::move(id)), format_(format) {
  seq_dir_ = (fs::path(root_) / "sequences" / id_).string();
  const fs::path velo = fs::path(seq_dir_) / "velodyne";
  if (!fs::is_directory(velo)) throw Error(velo.string() + ": no velodyne directory for sequence " + id_);

  // Frames must be numbered 000000 .. N-1 without gaps: a missing frame is an error, not a silent skip.
  std::vector<std::size_t> indices;
  for (const auto& e : fs::directory_iterator(velo)) {
    if (e.path().extension() != ".bin") continue;
    const std::string stem = e.path().stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), ::isdigit))
      throw Error(e.path().string() + ": scan file name is not a frame number");
    indices.push_back(std::stoul(stem));
  }
  if (indices.empty()) throw Error(velo.string() + ": no .bin scans");
  std::sort(indices.begin(), indices.end());
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] != i)
      throw Error((velo / frame_file_name(i)).string() + ": missing frame (found " +
                  std::to_string(indices.size()) + " scans, numbering has a gap)");
  frame_count_ = indices.size();

  const fs::path times = fs::path(seq_dir_) / "times.txt";
  if (fs::exists(times)) {
    times_ = read_times(times.string());
    if (times_.size() < frame_count_)
      throw Error(times.string() + ": " + std::to_string(times_.size()) + " timestamps for " +
                  std::to_string(frame_count_) + " scans");
  }
  const fs::path calib = fs::path(seq_dir_) / "calib.txt";
  if (fs::exists(calib)) calib_ = read_calib(calib.string());

  const fs::path truth = fs::path(root_) / "truth" / (id_ + ".txt");
  const fs::path poses = source == PoseSource::exact && fs::exists(truth) ? truth : fs::path(root_) / "poses" / (id_ + ".txt");
  if (fs::exists(poses)) {
    gt_camera_ = read_poses(poses.string());
    if (gt_camera_.size() < frame_count_) {
      // A fixture may hold only the first scans of a sequence, but never fewer poses than scans.
      throw Error(poses.string() + ": " + std::to_string(gt_camera_.size()) + " poses for " +
                  std::to_string(frame_count_) + " scans");
    }
    if (!calib_) log_warn(poses.string() + ": ground truth without calib.txt; using Tr = identity");
  }
}

std::string KittiSequence::velodyne_path(std::size_t i) const {
  if (i >= frame_count_)
    throw Error("sequence " + id_ + ": frame " + std::to_string(i) + " out of range (size " +
                std::to_string(frame_count_) + ")");
  return (fs::path(seq_dir_) / "velodyne" / frame_file_name(i)).string();
}

PointCloud KittiSequence::cloud(std::size_t i, BinReadStats* stats) const {
  return read_velodyne_bin(velodyne_path(i), format_, stats);
}

double KittiSequence::time(std::size_t i) const {
  if (i >= frame_count_) throw Error("sequence " + id_ + ": time of frame " + std::to_string(i) + " out of range");
  return times_.empty() ? 0.1 * double(i) : times_[i];
}

const Calibration& KittiSequence::calib() const {
  if (!calib_) throw Error("sequence " + id_ + ": no calib.txt");
  return *calib_;
}

const Pose& KittiSequence::gt_camera(std::size_t i) const {
  if (i >= gt_camera_.size()) throw Error("sequence " + id_ + ": no ground truth for frame " + std::to_string(i));
  return gt_camera_[i];
}

Pose KittiSequence::gt_lidar(std::size_t i) const { return lidar_pose_from_camera(gt_camera(i), Tr()); }

FrameSkipView::FrameSkipView(std::size_t sequence_size, std::size_t delta, std::size_t first,
                             std::optional<std::size_t> last) {
  if (delta == 0) throw Error("frame skip delta must be >= 1");
  if (sequence_size == 0) throw Error("frame skip view of an empty sequence");
  const std::size_t end = std::min(last.value_or(sequence_size - 1), sequence_size - 1);
  if (first > end)
    throw Error("first frame " + std::to_string(first) + " is beyond the last frame " + std::to_string(end));
  for (std::size_t i = first; i <= end; i += delta) frames_.push_back(i);
}

}  // namespace sp
