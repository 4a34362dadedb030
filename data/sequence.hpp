#pragma once
// A KITTI odometry sequence on disk: frame count, clouds, times, ground truth, and a frame-skip view.
#include <optional>
#include <string>
#include <vector>

#include "data/kitti_io.hpp"

namespace sp {

// Which trajectory a sequence's ground truth is: the reference of poses/NN.txt (what KITTI gives and the
// devkit evaluates against), or the exact one of truth/NN.txt where a simulated reference has errors
// (sim_config.hpp's ReferenceConfig), for training labels and pair errors; poses/ where truth/ is absent.
enum class PoseSource { reference, exact };

class KittiSequence {
 public:
  // root: the dataset root holding sequences/ and poses/; id: "00".."21" (or any directory name).
  // Throws when the velodyne directory is missing, empty, or has a gap in its frame numbering.
  KittiSequence(std::string root, std::string id, BinFormat format = BinFormat::xyzi,
                PoseSource source = PoseSource::reference);

  const std::string& id() const { return id_; }
  const std::string& root() const { return root_; }
  std::size_t size() const { return frame_count_; }
  std::string velodyne_path(std::size_t i) const;
  PointCloud cloud(std::size_t i, BinReadStats* stats = nullptr) const;

  bool has_times() const { return !times_.empty(); }
  double time(std::size_t i) const;  // 0.1 s steps when times.txt is absent

  bool has_calib() const { return calib_.has_value(); }
  const Calibration& calib() const;
  Pose Tr() const { return calib_ ? calib_->Tr : Pose::Identity(); }

  bool has_ground_truth() const { return !gt_camera_.empty(); }
  const Pose& gt_camera(std::size_t i) const;  // as in poses/NN.txt
  Pose gt_lidar(std::size_t i) const;          // Tr^-1 P_i Tr: LiDAR frame i in LiDAR frame 0

 private:
  std::string root_, id_, seq_dir_;
  BinFormat format_;
  std::size_t frame_count_ = 0;
  std::vector<double> times_;
  std::optional<Calibration> calib_;
  std::vector<Pose> gt_camera_;
};

// Every delta-th frame of [first, last]: the frames fed to odometry in a frame-skip experiment.
class FrameSkipView {
 public:
  FrameSkipView(std::size_t sequence_size, std::size_t delta, std::size_t first = 0,
                std::optional<std::size_t> last = std::nullopt);
  std::size_t size() const { return frames_.size(); }
  std::size_t frame(std::size_t k) const { return frames_.at(k); }  // original frame index of item k
  const std::vector<std::size_t>& frames() const { return frames_; }

 private:
  std::vector<std::size_t> frames_;
};

}  // namespace sp
