// sp_pseudo_gt: pseudo ground truth of a drive without GPS/IMU: GICP odometry chained
// from a constant-velocity guess, then every consecutive pair refined by GICP from the chained pose.
//   sp_pseudo_gt ROOT --seq NN [--output DIR] [--last L] [--config FILE] [--quiet]
// Writes DIR/poses/NN.txt (KITTI format, camera frame through the sequence's calib Tr, first pose
// identity: a drop-in poses/ file for --poses of sp_register_bench, sp_eval --gt, training) and
// DIR/NN_chained.txt (the chaining pass alone, for comparison).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "common/config.hpp"
#include "common/error.hpp"
#include "common/progress.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "evaluation/registration/pseudo_ground_truth.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Pseudo ground truth: chained GICP odometry, each consecutive pair refined by GICP"};
  std::string root, seq_id, output = "results/pseudo_gt", config;
  bool quiet = false;
  int last = -1;
  app.add_option("root", root, "dataset root with sequences/NN (KITTI odometry layout)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--seq", seq_id, "sequence id, e.g. 81")->required();
  app.add_option("--output", output, "directory: writes poses/NN.txt and NN_chained.txt (default results/pseudo_gt)");
  app.add_option("--config", config, "YAML with the chain / refine sections (evaluation/registration/pseudo_ground_truth.hpp)")
      ->check(CLI::ExistingFile);
  app.add_option("--last", last, "last frame (default: the whole sequence)")->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", quiet, "no progress bar");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto cfg = sp::load_config<sp::PseudoGroundTruthConfig>(config);
    const sp::KittiSequence seq(root, seq_id);
    if (!seq.has_calib()) std::fprintf(stderr, "sp_pseudo_gt: %s has no calib.txt: poses written in the LiDAR frame\n", seq_id.c_str());
    const std::size_t frames = last >= 0 ? std::min(seq.size(), std::size_t(last) + 1) : seq.size();
    sp::ProgressBar bar("pseudo gt " + seq_id, 2 * (frames - 1), !quiet);
    const auto pg = sp::pseudo_ground_truth(
        frames, [&](std::size_t i) { return seq.cloud(i); }, cfg, [&](std::size_t k) { bar.update(k); });
    bar.finish();
    const auto out = std::filesystem::path(output);
    std::filesystem::create_directories(out / "poses");
    sp::write_poses((out / "poses" / (seq_id + ".txt")).string(), sp::camera_poses_from_lidar(pg.poses, seq.Tr()));
    sp::write_poses((out / (seq_id + "_chained.txt")).string(), sp::camera_poses_from_lidar(pg.chained, seq.Tr()));
    double length = 0;
    for (std::size_t i = 1; i < pg.poses.size(); ++i)
      length += (pg.poses[i].translation() - pg.poses[i - 1].translation()).norm();
    std::printf("sequence %s: %zu frames, %.1f m; %d pairs refined, %d kept the chained pose\nwritten: %s/poses/%s.txt, %s/%s_chained.txt\n",
                seq_id.c_str(), frames, length, pg.refined, pg.kept_chained, output.c_str(), seq_id.c_str(),
                output.c_str(), seq_id.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_pseudo_gt: error: %s\n", e.what());
    return 1;
  }
}
