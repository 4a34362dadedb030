#pragma once
// Everything sp_odom writes for a run, as it is produced (a long run never loses finished work):
//   DIR/NN.txt              poses, KITTI devkit format (or TUM's), one line per processed frame, flushed per line
//   DIR/NN_frames.txt       the original frame index of each pose line, flushed per line
//   DIR/NN_config.yaml      the effective config, written first
//   DIR/NN_diagnostics.tsv  a line a frame, flushed: front-end status, scan-to-map quality, map size, stage times
//   DIR/NN_summary.json     at the end: counts, map size, per-stage timings, rate, peak RSS
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/pose.hpp"
#include "data/kitti_io.hpp"
#include "pipeline/odometry_pipeline.hpp"

namespace sp {

struct RunInfo {
  std::string sequence;  // NN: the files' stem
  std::string frontend;
  std::size_t skip = 1;
  PoseFormat format = PoseFormat::kitti;  // of NN.txt (sp_odom --format)
};

class RunWriter {
 public:
  // Creates DIR and writes NN_config.yaml; opens the per-frame files. Throws sp::Error naming a file that
  // cannot be written.
  RunWriter(const std::string& dir, const RunInfo& info, const std::string& config_yaml);

  // One processed frame: its pose in the output frame (camera or LiDAR), its time stamp (s; written by the
  // TUM format), its result and what reading dropped.
  void write_frame(std::size_t frame, double time, const Pose& T_out, const FrameResult& r, const BinReadStats& read);
  // The end of the run: NN_summary.json from the pipeline's counters and timings.
  void write_summary(const OdometryPipeline& pipeline, double wall_s);

  std::size_t dropped_points() const { return dropped_points_; }
  std::size_t degenerate_frames() const { return degenerate_frames_; }
  std::size_t map_points_max() const { return map_points_max_; }
  const std::string& poses_path() const { return poses_.path(); }
  const std::string& frames_path() const { return frames_path_; }
  // Every file of the run, space-separated (the summary's last line on the terminal).
  std::string files() const;

 private:
  RunInfo info_;
  std::filesystem::path dir_;  // first: created before the files below are opened
  std::string config_path_, frames_path_, diagnostics_path_, summary_path_;
  PoseFileWriter poses_;
  std::ofstream frames_, diagnostics_;
  std::size_t dropped_points_ = 0, degenerate_frames_ = 0, map_points_max_ = 0;
};

// Peak resident memory of this process in MiB.
long peak_rss_mib();

}  // namespace sp
