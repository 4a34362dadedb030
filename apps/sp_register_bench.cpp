// sp_register_bench: the registration benchmark of the paper's Table 1 on a dataset root (real KITTI when
// given, the simulated KITTI-like set otherwise): sources every 30 frames of 08-10, all targets within 5 m,
// every method from identity, errors against ground truth.
//   sp_register_bench [--kitti-root ROOT] [--seqs 08,09,10] [--methods icp_p2p,icp_p2plane,gicp,ndt,loam]
//                     [--max-pairs N] [--skip-first F] [--threads T] [--output DIR] [--config FILE]
//                     [--weights FILE]   (StickyPillars: --methods ...,stickypillars) [--elevation-correction DEG]
//   sp_register_bench --by-displacement [--kitti-root ROOT] --seqs NN [--poses REF.txt] [--bin-width 2]
//                     [--max-displacement 16] [--pairs-per-bin 12] [--selectors smoothness,structure]
//                     [--keypoint-selector NAME] [--refine-reference] [--methods ...]   (pairs binned by true
//                     displacement, with key-point counterparts; evaluation/registration/displacement_bench.hpp)
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "data/frames.hpp"
#include "data/kitti_io.hpp"
#include "data/sequence.hpp"
#include "evaluation/registration/displacement_bench.hpp"
#include "evaluation/registration/registration_bench.hpp"
#include "simulator/dataset.hpp"

namespace {
struct BenchAppConfig {
  sp::DatasetSourceConfig dataset;
  sp::RegistrationBenchConfig bench;
  sp::DisplacementBenchConfig displacement;
  template <class V>
  void visit(V& v) {
    v.section("dataset", dataset);
    v.section("bench", bench);
    v.section("displacement", displacement);
  }
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Registration benchmark (the paper's Table 1)"};
  std::string root, output = "results/registration", config;
  std::vector<std::string> seqs, methods = sp::registration_method_names();
  int max_pairs = -1, skip_first = -1, threads = 1;
  bool quiet = false, no_paper = false;
  app.add_option("--kitti-root", root, "dataset root with sequences/ and poses/");
  app.add_option("--seqs", seqs, "test sequences (default 08,09,10)")->delimiter(',');
  app.add_option("--methods", methods, "methods to run (none: key-point counterparts only, with --by-displacement)")
      ->delimiter(',');
  app.add_option("--max-pairs", max_pairs, "at most this many pairs a sequence (even subsample; 0: all)");
  app.add_option("--skip-first", skip_first, "drop the first frames of each sequence (paper: 500 of real 08)");
  app.add_option("--threads", threads, "pairs registered in parallel (timings stay per pair and core)")->check(CLI::PositiveNumber);
  app.add_option("--output", output, "directory for the per-pair CSV, the table and the JSON");
  app.add_option("--config", config, "YAML with dataset / bench sections")->check(CLI::ExistingFile);
  std::string weights;
  app.add_option("--weights", weights, "StickyPillars weights (for --methods ...,stickypillars)")->check(CLI::ExistingFile);
  app.add_flag("--quiet", quiet, "no progress bar");
  app.add_flag("--no-paper", no_paper, "leave out the paper's reference rows");
  // --by-displacement: the matcher measured where it fails, far-apart pairs.
  bool by_displacement = false;
  std::string poses_file, keypoint_selector;
  double bin_width = -1, max_displacement = -1;
  int pairs_per_bin = -1;
  std::vector<std::string> selectors;
  app.add_flag("--by-displacement", by_displacement,
               "pairs of each sequence binned by true displacement (0-2, 2-4, ... m) instead of the paper's protocol; "
               "per bin: success, refusals, errors, and key-point counterparts (see docs/generalization.md)");
  app.add_option("--poses", poses_file,
                 "--by-displacement: reference poses of the one sequence in --seqs, KITTI format in the camera frame "
                 "(like poses/NN.txt; e.g. KISS-ICP's or sp_pseudo_gt's output for a drive without ground truth)")
      ->check(CLI::ExistingFile);
  app.add_option("--bin-width", bin_width, "--by-displacement: bin width in m (default 2)");
  app.add_option("--max-displacement", max_displacement, "--by-displacement: pairs at least this far apart are not drawn (m, default 16)");
  app.add_option("--pairs-per-bin", pairs_per_bin, "--by-displacement: even subsample of each bin (default 12)");
  app.add_option("--selectors", selectors,
                 "--by-displacement: key-point selectors whose true counterparts are counted (smoothness = the paper's "
                 "Eq. 1, structure; default: the matcher config's)")
      ->delimiter(',');
  bool refine_reference = false;
  app.add_flag("--refine-reference", refine_reference,
               "--by-displacement: refine each pair's reference pose by GICP from it (for --poses of a drive without "
               "ground truth: chained poses drift by the size of the 0.1 m counterpart threshold)");
  app.add_option("--keypoint-selector", keypoint_selector,
                 "key-point selector of the StickyPillars method (overrides bench.methods.matcher.keypoints.selector)");
  double elevation_correction = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--elevation-correction", elevation_correction,
                 "raise every point by DEG before any method registers it (overrides "
                 "bench.methods.elevation_correction_deg; default 0.205, KITTI's artefact; 0: the scans as stored)")
      ->check(CLI::Range(-sp::kMaxElevationCorrectionDeg, sp::kMaxElevationCorrectionDeg));
  CLI11_PARSE(app, argc, argv);
  try {
    BenchAppConfig cfg = sp::load_config<BenchAppConfig>(config);
    if (!seqs.empty()) {
      cfg.bench.sequences.clear();
      for (const auto& s : seqs) cfg.bench.sequences.push_back(std::stoi(s));
    }
    if (max_pairs >= 0) cfg.bench.max_pairs = max_pairs;
    if (!weights.empty()) cfg.bench.methods.stickypillars_weights = weights;
    if (skip_first >= 0) cfg.bench.skip_first = skip_first;
    if (!keypoint_selector.empty()) cfg.bench.methods.matcher.keypoints.selector = keypoint_selector;
    if (!std::isnan(elevation_correction)) cfg.bench.methods.elevation_correction_deg = elevation_correction;
    if (bin_width > 0) cfg.displacement.bin_width = bin_width;
    if (max_displacement > 0) cfg.displacement.max_displacement = max_displacement;
    if (pairs_per_bin > 0) cfg.displacement.pairs_per_bin = pairs_per_bin;
    if (refine_reference) cfg.displacement.refine_reference = true;
    if (!poses_file.empty() && cfg.bench.sequences.size() != 1)
      throw sp::Error("--poses gives the reference of one sequence: name exactly one in --seqs");
    if (!by_displacement && (!poses_file.empty() || !selectors.empty()))
      throw sp::Error("--poses and --selectors belong to --by-displacement");
    std::vector<std::string> ids;
    for (double s : cfg.bench.sequences) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "%02d", int(s));
      ids.push_back(buf);
    }
    const sp::DatasetRoot source = sp::resolve_dataset_root(root, cfg.dataset, ids);
    sp::simulate_missing(source, cfg.dataset, "sp_register_bench");  // the embedded default, generated when missing
    const std::string data_root = source.root;
    std::filesystem::create_directories(output);
    const auto out = std::filesystem::path(output);
    sp::write_text_file((out / "config.yaml").string(), sp::config_to_yaml(cfg));
    if (methods == std::vector<std::string>{"none"}) methods.clear();
    if (by_displacement) {
      if (selectors.empty()) selectors = {cfg.bench.methods.matcher.keypoints.selector};
      for (const auto& id : ids) {
        sp::KittiSequence seq(data_root, id, sp::BinFormat::xyzi, sp::PoseSource::exact);  // the method, not the reference
        std::vector<sp::Pose> poses;
        if (!poses_file.empty()) {
          poses = sp::lidar_poses_from_camera(sp::read_poses(poses_file), seq.Tr());
          if (poses.size() != seq.size())
            throw sp::Error(poses_file + ": " + std::to_string(poses.size()) + " poses, but sequence " + id + " has " +
                            std::to_string(seq.size()) + " scans");
        } else {
          if (!seq.has_ground_truth())
            throw sp::Error("sequence " + id + " under " + data_root + " has no poses/" + id + ".txt: give --poses");
          for (std::size_t i = 0; i < seq.size(); ++i) poses.push_back(seq.gt_lidar(i));
        }
        const auto rep = sp::run_displacement_bench(data_root, id, poses, methods, selectors, cfg.bench.methods,
                                                    cfg.displacement, (out / ("displacement_" + id + ".csv")).string(),
                                                    threads, !quiet);
        const std::string md = sp::displacement_report_markdown(rep);
        std::printf("Registration by displacement on %s, sequence %s%s%s\n\n%s\n", data_root.c_str(), id.c_str(),
                    poses_file.empty() ? "" : ", reference ", poses_file.c_str(), md.c_str());
        sp::write_text_file((out / ("displacement_" + id + ".md")).string(), md);
        sp::write_text_file((out / ("displacement_" + id + ".json")).string(), sp::displacement_report_json(rep));
        std::printf("written: %s/displacement_%s.{csv,md,json}\n", output.c_str(), id.c_str());
      }
      return 0;
    }
    const auto rows = sp::run_registration_bench(data_root, methods, cfg.bench, (out / "registration_pairs.csv").string(),
                                                 threads, !quiet);
    const std::string table = sp::registration_table_markdown(rows, !no_paper);
    std::printf("Registration on %s, sequences", data_root.c_str());
    for (const auto& id : ids) std::printf(" %s", id.c_str());
    std::printf(" (times on one core a pair)\n\n%s", table.c_str());
    sp::write_text_file((out / "registration.md").string(), table);
    nlohmann::json j;
    j["root"] = data_root;
    for (const auto& r : rows) {
      const auto& s = r.summary;
      j["methods"][r.method] = {{"label", r.label},       {"rot_mean_deg", s.rot_mean}, {"rot_max_deg", s.rot_max},
                                {"trans_mean_m", s.trans_mean}, {"trans_max_m", s.trans_max}, {"time_mean_s", s.time_mean_ms / 1000.0},
                                {"recall", s.recall},     {"pairs", s.pairs},         {"refused", s.refused}};
    }
    sp::write_text_file((out / "registration.json").string(), j.dump(2) + "\n");
    std::printf("\nwritten: %s/{registration_pairs.csv,registration.md,registration.json,config.yaml}\n", output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_register_bench: error: %s\n", e.what());
    return 1;
  }
}
