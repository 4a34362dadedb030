// sp_simulate: KITTI-format LiDAR sequences from the simulator.
//   sp_simulate --output ROOT --seq NN [--frames N] [--profile urban|residential|highway|country] [--seed S]
//               [--poses KITTI_POSES_FILE] [--calib CALIB] [--config FILE] [--motion-distortion]
//               [--realism clean|basic|kitti]
//   sp_simulate --output ROOT --dataset [--full] [--frames N] [--seed S] [--kitti-poses DIR] [--only 07,08]
//               [--realism clean|basic|kitti]
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/error.hpp"
#include "simulator/dataset.hpp"
#include "simulator/simulator.hpp"

int main(int argc, char** argv) {
  CLI::App app{"KITTI-format LiDAR simulator (HDL-64E, procedural worlds)"};
  std::string output, seq = "00", profile, poses, calib, config, realism;
  int frames = 0, seed = 1, threads = 0;
  bool dataset = false, full = false, quiet = false, distortion = false;
  std::string kitti_poses;
  std::vector<std::string> only;
  app.add_option("--output", output, "dataset root to write (sequences/NN, poses/NN.txt)");
  app.add_option("--seq", seq, "sequence id, e.g. 08");
  app.add_option("--frames", frames, "number of frames (default 200; all poses with --poses)")->check(CLI::PositiveNumber);
  app.add_option("--profile", profile, "scene profile")->check(CLI::IsMember({"urban", "residential", "highway", "country"}));
  app.add_option("--seed", seed, "random seed")->check(CLI::NonNegativeNumber);
  app.add_option("--poses", poses, "KITTI ground-truth pose file to drive along")->check(CLI::ExistingFile);
  app.add_option("--calib", calib, "calib.txt whose Tr converts --poses (default: the simulator's)")->check(CLI::ExistingFile);
  app.add_option("--realism", realism,
                 "error preset of the sensor and the reference (default: the config's, kitti): clean (exact "
                 "geometry), basic, kitti (the measured errors of KITTI's sensor and reference; docs/realism.md)")
      ->check(CLI::IsMember({"clean", "basic", "kitti"}));
  app.add_option("--config", config, "simulator YAML (see configs/simulator.yaml)")->check(CLI::ExistingFile);
  app.add_option("--threads", threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("--motion-distortion", distortion, "move the sensor along the sweep (off as in KITTI's use)");
  app.add_flag("--dataset", dataset, "write the KITTI-like set 00-10 (train 00-06, test 07-10)");
  app.add_flag("--full", full, "with --dataset: KITTI's real sequence lengths");
  app.add_option("--kitti-poses", kitti_poses, "with --dataset: directory of real poses/NN.txt to drive along")
      ->check(CLI::ExistingDirectory);
  app.add_option("--only", only, "with --dataset: a subset of sequences")->delimiter(',');
  app.add_flag("--quiet", quiet, "no progress bar");
  bool print_config = false, no_scans = false;
  app.add_flag("--no-scans", no_scans, "write the trajectory files only (poses/, truth/, calib.txt, times.txt; scans "
               "already there are kept): a reference's own error against the exact trajectory in seconds, or "
               "another reference for the same scans");
  app.add_flag("--print-config", print_config, "print the effective config (YAML) and exit");
  CLI11_PARSE(app, argc, argv);

  try {
    if (output.empty() && !print_config) throw sp::Error("--output is required");
    if (dataset) {
      sp::DatasetRequest req;
      req.output_root = output;
      req.frames = frames;
      req.full = full;
      req.seed = seed;
      req.kitti_poses_dir = kitti_poses;
      req.config_file = config;
      req.realism = realism;
      req.only = only;
      req.progress = !quiet;
      const int n = sp::simulate_dataset(req);
      std::printf("wrote %d sequences under %s\n", n, output.c_str());
      return 0;
    }
    sp::SequenceRequest req;
    req.output_root = output;
    req.sequence = seq;
    req.config = sp::load_simulator_config(config, profile, realism);
    if (frames > 0) req.config.frames = frames;
    else if (!poses.empty()) req.config.frames = 1000000;  // every pose of the file
    if (app.count("--seed")) req.config.seed = seed;
    if (threads > 0) req.config.threads = threads;
    if (distortion) req.config.sensor.motion_distortion = true;
    if (print_config) {
      std::fputs(sp::config_to_yaml(req.config).c_str(), stdout);
      return 0;
    }
    req.poses_file = poses;
    req.calib_file = calib;
    req.progress = !quiet;
    req.scans = !no_scans;
    const sp::SequenceResult r = sp::simulate_sequence(req);
    if (no_scans)
      std::printf("wrote %s: %zu poses, no scans (--no-scans)\n", r.sequence_dir.c_str(), r.frames);
    else
      std::printf("wrote %s: %zu scans (%.0f points a scan), route %.0f m, world %zu triangles\n", r.sequence_dir.c_str(),
                  r.frames, double(r.points) / double(r.frames), r.route_length_m, r.triangles);
    std::printf("time: world %.2f s, scans %.2f s (%.1f scans/s)\n", r.seconds_world, r.seconds_scans,
                double(r.frames) / r.seconds_scans);
    std::printf("files: %s/{velodyne/*.bin,calib.txt,times.txt,simulator.yaml} %s/poses/%s.txt\n",
                r.sequence_dir.c_str(), output.c_str(), seq.c_str());
    if (!req.config.reference.exact())
      std::printf("the exact trajectory (poses/ is the reference with its errors): %s/truth/%s.txt\n", output.c_str(),
                  seq.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_simulate: error: %s\n", e.what());
    return 1;
  }
}
