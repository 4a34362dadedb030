// sp_odom: LiDAR odometry (A-LOAM features, a front-end, A-LOAM scan-to-map mapping) on a KITTI-layout
// sequence; the front-end is StickyPillars by default (shipped weights), or A-LOAM's step, or constant velocity.
//   sp_odom [--kitti-root ROOT] --seq NN [--skip D] [--frontend stickypillars|loam|cv] [--output DIR]
//           [--first F] [--last L] [--config FILE] [--weights FILE] [--format kitti|tum]
//           [--save-map FILE.pcd|.ply] [--map-leaf M] [--save-scans DIR]
// Writes DIR/NN.txt (devkit format: camera frame via Tr when calib.txt exists, first pose identity, one line
// per processed frame, flushed per line), DIR/NN_frames.txt (the original frame index of each line),
// DIR/NN_config.yaml (the effective config), DIR/NN_summary.json (frames, warnings, fallbacks, degeneracy
// counts, map size, stage timings) and DIR/NN_diagnostics.tsv (one line a frame, flushed: front-end status,
// scan-to-map observability and fit, map size, stage times). The dataset root is --kitti-root, else the config's
// dataset.kitti_root, else $SP_KITTI_ROOT, else a simulated KITTI-like sequence (generated when missing).
// --format tum writes NN.txt as TUM (t tx ty tz qx qy qz qw, t from times.txt). --save-map writes the mapped
// points of the whole run (pipeline/odometry_pipeline.hpp keep_map), one a --map-leaf voxel, in the frame of the
// poses, at the end of the run and when interrupted; --save-scans writes DIR/%06d.pcd, each scan at its
// refined pose in that frame (a dense map). Both files are written beside and renamed: never torn.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "apps/odom_config.hpp"
#include "common/config.hpp"
#include "common/error.hpp"
#include "common/progress.hpp"
#include "data/cloud_file.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/sequence.hpp"
#include "pipeline/odometry_pipeline.hpp"
#include "pipeline/run_writer.hpp"
#include "simulator/dataset.hpp"

namespace {

// Set by SIGINT / SIGTERM and checked once a frame: the handler only stores the signal number (no I/O,
// async-signal-safe), the loop stops after the pose of the current frame is written and flushed. A second
// signal while that frame finishes takes the default action at once (the files are still a valid prefix).
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int signal) {
  if (g_stop_signal != 0) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_stop_signal = signal;
}

void print_stage(const char* name, const sp::StageStats& s) {
  std::printf("  %-10s mean %7.2f ms   p95 %7.2f ms\n", name, s.mean(), s.percentile(95));
}

// The closing summary on the terminal (the same numbers as NN_summary.json).
void print_report(const sp::OdometryPipeline& pipeline, const sp::RunWriter& out, std::size_t frames, double seconds) {
  const sp::PipelineTimings& t = pipeline.timings();
  std::printf("frames: %zu processed, %zu warnings, %zu front-end fallbacks (%zu ambiguous pairs placed from the "
              "prediction instead), %zu degenerate scans, %zu non-finite points dropped\n", pipeline.frames(),
              pipeline.warnings(), pipeline.fallbacks(), pipeline.ambiguous_placed(), out.degenerate_frames(),
              out.dropped_points());
  std::printf("scan-to-map: %zu frames geometry-degenerate, %zu poor fits, other guess kept %zu of %zu, %zu widened, "
              "%zu rescued; map %zu points (at most %zu, %zu cubes evicted)\n", pipeline.geometry_degenerate(),
              pipeline.poor_fits(), pipeline.second_guesses_kept(), pipeline.second_guesses(), pipeline.widened(),
              pipeline.rescued(), pipeline.mapping().map().points(), out.map_points_max(),
              pipeline.mapping().map().evicted_cubes());
  std::printf("time per frame:\n");
  print_stage("features", t.features);
  print_stage("front-end", t.front_end);
  print_stage("mapping", t.mapping);
  print_stage("  gather", t.map_gather);
  print_stage("  refine", t.map_refine);
  print_stage("  insert", t.map_insert);
  print_stage("total", t.total);
  std::printf("rate: %.1f Hz pipeline, %.1f Hz with reading (%.1f s)\n",
              t.total.mean() > 0 ? 1000.0 / t.total.mean() : 0.0, double(frames) / seconds, seconds);
  std::printf("peak RSS: %ld MiB\n", sp::peak_rss_mib());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A-LOAM LiDAR odometry on a KITTI-layout sequence"};
  std::string kitti_root, seq, frontend, output = "results", config_file, weights, format = "kitti", save_map,
      save_scans;
  double map_leaf = 0.2;
  std::size_t skip = 1, first = 0;
  std::optional<std::size_t> last;
  bool quiet = false;
  app.add_option("--kitti-root", kitti_root, "dataset root holding sequences/ (and poses/)");
  app.add_option("--seq", seq, "sequence id, e.g. 08")->required();
  app.add_option("--skip", skip, "feed every D-th frame")->check(CLI::Range(std::size_t(1), std::size_t(1000000)));
  app.add_option("--frontend", frontend, "front-end (default: the config's, stickypillars)")
      ->check(CLI::IsMember({"loam", "cv", "stickypillars"}));
  app.add_option("--weights", weights, "StickyPillars weights (default: models/stickypillars.safetensors)")
      ->check(CLI::ExistingFile);
  app.add_option("--output", output, "output directory");
  app.add_option("--first", first, "first frame");
  app.add_option("--last", last, "last frame (inclusive)");
  app.add_option("--config", config_file, "YAML config (see configs/aloam.yaml)")->check(CLI::ExistingFile);
  app.add_option("--format", format, "pose file format: kitti (the devkit's, default) or tum (t tx ty tz qx qy qz qw)")
      ->check(CLI::IsMember({"kitti", "tum"}));
  app.add_option("--save-map", save_map, "write the run's map (.pcd or .ply) in the frame of the poses");
  app.add_option("--map-leaf", map_leaf, "voxel leaf of the saved map (m)")->check(CLI::PositiveNumber);
  app.add_option("--save-scans", save_scans, "write each scan at its refined pose as DIR/%06d.pcd (a dense map)");
  app.add_flag("--quiet", quiet, "no progress bar");
  CLI11_PARSE(app, argc, argv);

  try {
    // 1. The configuration and the pipeline (an unavailable front-end is rejected before any output).
    sp::OdomConfig cfg = sp::load_config<sp::OdomConfig>(config_file);
    if (!frontend.empty()) cfg.pipeline.frontend = frontend;
    if (!weights.empty()) cfg.pipeline.stickypillars.weights = weights;
    if (!save_map.empty()) sp::cloud_format_of(save_map);  // a bad name is an error before the run, not after
    sp::OdometryPipeline pipeline(cfg.pipeline, skip);
    if (!save_map.empty()) pipeline.keep_map(map_leaf);

    // 2. The data: the sequence, the frames to feed, and Tr for camera-frame poses.
    const sp::DatasetRoot source = sp::resolve_dataset_root(kitti_root, cfg.dataset, {seq});
    sp::simulate_missing(source, cfg.dataset, "sp_odom");  // the embedded default, generated when missing
    cfg.dataset.kitti_root = source.root;
    const sp::KittiSequence sequence(cfg.dataset.kitti_root, seq);
    const sp::FrameSkipView view(sequence.size(), skip, first, last);
    // Tr from a 6-digit calib.txt is rigid only to ~1e-7; projected onto SO(3), P_0 = Tr Tr^-1 is exactly I.
    sp::Pose Tr = sequence.Tr();
    Tr.linear() = sp::nearest_rotation(Tr.linear());

    // 3. The outputs, written as they are produced.
    sp::RunWriter out(output, {seq, cfg.pipeline.frontend, skip, sp::pose_format_from_name(format)},
                      sp::config_to_yaml(cfg));
    if (!save_scans.empty()) std::filesystem::create_directories(save_scans);
    // Points of the world frame (the first scan's LiDAR frame) into the output frame of the poses.
    const sp::Pose T_out_w = sequence.has_calib() ? Tr : sp::Pose::Identity();
    // The map so far, in the output frame (p_out = Tr p_w with calib.txt): at the end, and when the run stops.
    const auto write_map = [&] {
      if (save_map.empty()) return;
      sp::write_cloud(save_map, sp::transformed(pipeline.kept_map()->points(), T_out_w));
      std::printf("map: %zu points (leaf %.2f m) in %s\n", pipeline.kept_map()->size(), map_leaf, save_map.c_str());
    };
    std::printf("sp_odom: sequence %s from %s, %zu of %zu frames (skip %zu), front-end %s, %s\n", seq.c_str(),
                cfg.dataset.kitti_root.c_str(), view.size(), sequence.size(), skip, cfg.pipeline.frontend.c_str(),
                sequence.has_calib() ? "camera-frame poses via Tr" : "no calib: LiDAR-frame poses");
    std::fflush(stdout);

    // 4. The run, frame by frame; an interruption leaves the files holding exactly the frames processed.
    sp::ProgressBar bar("sp_odom " + seq, view.size(), !quiet);
    sp::Stopwatch wall;
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    // One scan is read ahead, so that the pipeline works on it beside the current scan's mapping. A scan that
    // fails to read is reported after the frames before it are written.
    struct Read {
      sp::PointCloud cloud;
      sp::BinReadStats stats;
      std::exception_ptr failure;
    };
    const auto read = [&](std::size_t k) {
      Read r;
      try {
        r.cloud = sequence.cloud(view.frame(k), &r.stats);
      } catch (...) {
        r.failure = std::current_exception();
      }
      return r;
    };
    Read curr = view.size() > 0 ? read(0) : Read{};
    for (std::size_t k = 0; k < view.size(); ++k) {
      if (curr.failure) {
        write_map();
        std::rethrow_exception(curr.failure);
      }
      if (g_stop_signal != 0) {
        write_map();
        std::fprintf(stderr, "\nsp_odom: interrupted by %s after %zu of %zu frames; %s and %s hold the %zu frames "
                     "written\n", g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM", k, view.size(),
                     out.poses_path().c_str(), out.frames_path().c_str(), k);
        return 128 + g_stop_signal;  // the shell's convention: 130 for SIGINT, 143 for SIGTERM
      }
      const std::size_t frame = view.frame(k);
      Read next = k + 1 < view.size() ? read(k + 1) : Read{};
      const bool ahead = k + 1 < view.size() && !next.failure;
      const sp::FrameResult r = pipeline.process(curr.cloud, ahead ? &next.cloud : nullptr);
      out.write_frame(frame, sequence.time(frame),
                      sequence.has_calib() ? sp::camera_pose_from_lidar(r.T_w_curr, Tr) : r.T_w_curr, r, curr.stats);
      if (!save_scans.empty()) {
        // The scan as the pipeline saw it (its elevation artefact undone), at its refined pose.
        sp::PointCloud points = curr.cloud;
        sp::correct_elevation(points, cfg.pipeline.elevation_correction_deg);
        sp::write_cloud((std::filesystem::path(save_scans) / sp::frame_file_name(frame)).replace_extension(".pcd").string(),
                        sp::transformed(points, T_out_w * r.T_w_curr));
      }
      bar.update(k + 1);
      curr = std::move(next);
    }
    bar.finish();

    // 5. The summary.
    const double seconds = wall.elapsed_ms() / 1000.0;
    print_report(pipeline, out, view.size(), seconds);
    write_map();
    out.write_summary(pipeline, seconds);
    std::printf("files: %s\n", out.files().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_odom: error: %s\n", e.what());
    return 1;
  }
}
