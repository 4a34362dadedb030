// sp_pseudo_gt: pseudo ground truth of a drive without GPS/IMU: chained odometry (sp_odom's pipeline with
// the A-LOAM front-end by default, or GICP from a constant-velocity guess), with --refine every consecutive
// pair refined by GICP from the chained pose.
//   sp_pseudo_gt ROOT --seq NN [--output DIR] [--last L] [--config FILE] [--chain odometry|gicp]
//                [--chain-frontend loam|stickypillars|cv] [--chain-config FILE] [--refine] [--quiet]
//                [--elevation-correction DEG]
// Writes DIR/poses/NN.txt (KITTI format, camera frame through the sequence's calib Tr, first pose
// identity: a drop-in poses/ file for --poses of sp_register_bench, sp_eval --gt, training),
// DIR/NN_chained.txt (the chaining pass alone, for comparison) and DIR/config.yaml (the effective config).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "common/config.hpp"
#include "common/error.hpp"
#include "common/progress.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "evaluation/registration/pseudo_ground_truth.hpp"
#include "odom_config.hpp"
#include "pipeline/odometry_pipeline.hpp"

namespace {

// The chain from sp_odom's pipeline at delta 1: LiDAR poses in the first scan's frame.
std::vector<sp::Pose> odometry_chain(const sp::KittiSequence& seq, std::size_t frames, const sp::PipelineConfig& cfg,
                                     sp::ProgressBar& bar) {
  sp::OdometryPipeline pipeline(cfg, 1);
  std::vector<sp::Pose> poses;
  poses.reserve(frames);
  sp::PointCloud curr = seq.cloud(0);
  for (std::size_t i = 0; i < frames; ++i) {
    sp::PointCloud next = i + 1 < frames ? seq.cloud(i + 1) : sp::PointCloud{};
    poses.push_back(pipeline.process(curr, i + 1 < frames ? &next : nullptr).T_w_curr);
    curr = std::move(next);
    if (i > 0) bar.update(i);
  }
  return poses;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pseudo ground truth: chained odometry (A-LOAM by default), with --refine each pair refined by GICP"};
  std::string root, seq_id, output = "results/pseudo_gt", config;
  bool quiet = false;
  int last = -1;
  app.add_option("root", root, "dataset root with sequences/NN (KITTI odometry layout)")->required()->check(CLI::ExistingDirectory);
  app.add_option("--seq", seq_id, "sequence id, e.g. 81")->required();
  app.add_option("--output", output, "directory: writes poses/NN.txt and NN_chained.txt (default results/pseudo_gt)");
  app.add_option("--config", config, "YAML with the chain / refine sections (evaluation/registration/pseudo_ground_truth.hpp)")
      ->check(CLI::ExistingFile);
  app.add_option("--last", last, "last frame (default: the whole sequence)")->check(CLI::NonNegativeNumber);
  std::string chain = "odometry", chain_frontend = "loam", chain_config;
  app.add_option("--chain", chain, "the chaining pass: odometry (sp_odom's pipeline, default) or gicp (GICP from a "
                 "constant-velocity guess)")->check(CLI::IsMember({"odometry", "gicp"}));
  app.add_option("--chain-frontend", chain_frontend, "front-end of the odometry chain (default loam: A-LOAM, "
                 "independent of the matcher)")->check(CLI::IsMember({"loam", "stickypillars", "cv"}));
  app.add_option("--chain-config", chain_config, "sp_odom YAML config of the odometry chain (configs/aloam.yaml)")
      ->check(CLI::ExistingFile);
  bool refine = false;
  app.add_flag("--refine", refine, "refine each consecutive pair by GICP from the chain (the config's refine_pairs)");
  app.add_flag("--quiet", quiet, "no progress bar");
  double elevation_correction = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--elevation-correction", elevation_correction,
                 "raise every point by DEG before it is registered, in the chain and the refinement (overrides the "
                 "config's elevation_correction_deg and the odometry chain's pipeline.elevation_correction_deg; "
                 "default 0.205, KITTI's artefact; 0: the scans as stored)")
      ->check(CLI::Range(-sp::kMaxElevationCorrectionDeg, sp::kMaxElevationCorrectionDeg));
  CLI11_PARSE(app, argc, argv);
  try {
    auto cfg = sp::load_config<sp::PseudoGroundTruthConfig>(config);
    cfg.refine_pairs = cfg.refine_pairs || refine;
    if (!std::isnan(elevation_correction)) cfg.elevation_correction_deg = elevation_correction;
    const sp::KittiSequence seq(root, seq_id);
    if (!seq.has_calib()) std::fprintf(stderr, "sp_pseudo_gt: %s has no calib.txt: poses written in the LiDAR frame\n", seq_id.c_str());
    const std::size_t frames = last >= 0 ? std::min(seq.size(), std::size_t(last) + 1) : seq.size();
    sp::ProgressBar bar("pseudo gt " + seq_id, (cfg.refine_pairs ? 2 : 1) * (frames - 1), !quiet);
    std::vector<sp::Pose> odometry;
    if (chain == "odometry") {
      sp::OdomConfig odom = sp::load_config<sp::OdomConfig>(chain_config);
      odom.pipeline.frontend = chain_frontend;
      if (!std::isnan(elevation_correction)) odom.pipeline.elevation_correction_deg = elevation_correction;
      odometry = odometry_chain(seq, frames, odom.pipeline, bar);
    }
    const auto pg = sp::pseudo_ground_truth(
        frames, [&](std::size_t i) { return seq.cloud(i); }, cfg, [&](std::size_t k) { bar.update(k); },
        chain == "odometry" ? &odometry : nullptr);
    bar.finish();
    const auto out = std::filesystem::path(output);
    std::filesystem::create_directories(out / "poses");
    sp::write_poses((out / "poses" / (seq_id + ".txt")).string(), sp::camera_poses_from_lidar(pg.poses, seq.Tr()));
    sp::write_poses((out / (seq_id + "_chained.txt")).string(), sp::camera_poses_from_lidar(pg.chained, seq.Tr()));
    sp::write_text_file((out / "config.yaml").string(), sp::config_to_yaml(cfg));  // the effective config
    double length = 0;
    for (std::size_t i = 1; i < pg.poses.size(); ++i)
      length += (pg.poses[i].translation() - pg.poses[i - 1].translation()).norm();
    const std::string how = (chain == "odometry" ? "odometry (" + chain_frontend + ")" : std::string("gicp")) +
                            (cfg.refine_pairs ? "; " + std::to_string(pg.refined) + " pairs refined, " +
                                                    std::to_string(pg.kept_chained) + " kept the chained pose"
                                              : std::string("; pairs not refined"));
    std::printf("sequence %s: %zu frames, %.1f m; chain %s\nwritten: %s/poses/%s.txt, %s/%s_chained.txt, %s/config.yaml\n",
                seq_id.c_str(), frames, length, how.c_str(), output.c_str(), seq_id.c_str(),
                output.c_str(), seq_id.c_str(), output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_pseudo_gt: error: %s\n", e.what());
    return 1;
  }
}
