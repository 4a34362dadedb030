// sp_match: StickyPillars on two KITTI scans.
//   sp_match A.bin B.bin [--weights FILE] [--config FILE] [--json OUT.json] [--svg OUT.svg] [--gt-pose FILE]
//                        [--elevation-correction DEG]
// Prints the matches' summary and the pose T_a_b (maps B's points into A's frame). The JSON holds
// status ("ok" when a pose is returned), matches (kept matches), inliers, T_a_b (4x4 row-major) and more.
// Exit status 0 when the matcher ran (a refusal is a result, see status), 1 on errors.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.hpp"
#include "data/elevation_correction.hpp"
#include "data/kitti_io.hpp"
#include "matcher/analysis/match_svg.hpp"
#include "matcher/stickypillars.hpp"

namespace {

// 12 (KITTI 3x4) or 16 numbers, row-major, whitespace separated.
sp::Pose read_pose_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sp::Error("--gt-pose: cannot open '" + path + "'");
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  if (v.size() != 12 && v.size() != 16)
    throw sp::Error("--gt-pose: '" + path + "' must hold 12 or 16 numbers (row-major), has " + std::to_string(v.size()));
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < int(v.size()); ++i) T(i / 4, i % 4) = v[std::size_t(i)];
  return sp::Pose(T);
}

nlohmann::json row_major(const Eigen::Matrix4d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"StickyPillars: key-points, pillars, graph attention, optimal transport, pose of scan B in scan A"};
  std::string path_a, path_b, weights, config_path, json_path, svg_path, gt_path;
  int threads = -1;
  double elevation_correction = sp::kKittiElevationCorrectionDeg;
  app.add_option("A", path_a, "scan A (KITTI velodyne .bin)")->required()->check(CLI::ExistingFile);
  app.add_option("B", path_b, "scan B (KITTI velodyne .bin)")->required()->check(CLI::ExistingFile);
  app.add_option("--weights", weights, "safetensors weight file (default: the shipped models/stickypillars.safetensors)");
  app.add_option("--config", config_path, "matcher config YAML (configs/matcher.yaml lists every key)");
  app.add_option("--json", json_path, "write the result as JSON");
  app.add_option("--svg", svg_path, "write both scans from above with the match lines");
  app.add_option("--gt-pose", gt_path, "ground-truth T_a_b (file, 12 or 16 numbers row-major): colours the SVG");
  app.add_option("--threads", threads, "OpenMP threads (overrides the config; 0: default)");
  app.add_option("--elevation-correction", elevation_correction,
                 "raise every point by DEG before matching: KITTI's artefact, as sp_odom corrects it (default 0.205; "
                 "0: the scans as stored, for a sensor without it)")
      ->check(CLI::Range(-sp::kMaxElevationCorrectionDeg, sp::kMaxElevationCorrectionDeg));
  CLI11_PARSE(app, argc, argv);

  try {
    sp::MatcherConfig cfg = sp::load_config<sp::MatcherConfig>(config_path);
    if (threads >= 0) cfg.threads = threads;
    weights = sp::weights_or_default(weights, "--weights FILE");
    sp::StickyPillarsMatcher matcher(cfg, weights);
    sp::PointCloud a = sp::read_velodyne_bin(path_a), b = sp::read_velodyne_bin(path_b);
    sp::correct_elevation(a, elevation_correction);
    sp::correct_elevation(b, elevation_correction);
    const sp::MatchResult r = matcher.match(a, b);
    std::optional<sp::Pose> gt;
    if (!gt_path.empty()) gt = read_pose_file(gt_path);

    std::printf("key-points: %d in A, %d in B\n", r.keypoints_a.size(), r.keypoints_b.size());
    std::printf("matches: %zu kept (P >= %.2f), %d inliers%s\n", r.matches.size(), cfg.matching.min_confidence,
                r.inliers, r.sinkhorn_log_domain ? ", Sinkhorn in the log domain" : "");
    if (gt)
      std::printf("correct under --gt-pose (< %.2f m): %d of %zu\n", cfg.svg.correct_distance,
                  sp::correct_matches(r, *gt, cfg.svg.correct_distance), r.matches.size());
    std::printf("status: %s\n", sp::to_string(r.status).c_str());
    if (r.ok()) {
      std::printf("T_a_b:\n");
      const Eigen::Matrix4d& T = r.T_a_b.matrix();
      for (int i = 0; i < 4; ++i) std::printf("  % .6f % .6f % .6f % .6f\n", T(i, 0), T(i, 1), T(i, 2), T(i, 3));
    }
    const sp::MatchTimings& t = r.timings;
    std::printf("time [ms]: key-points %.1f, pillars %.1f, network %.1f, Sinkhorn %.1f, matches %.1f, pose %.1f, "
                "total %.1f\n", t.keypoints, t.pillars, t.network, t.sinkhorn, t.matching, t.pose, t.total);

    if (!json_path.empty()) {
      nlohmann::json j;
      j["status"] = sp::to_string(r.status);
      j["matches"] = r.matches.size();
      j["inliers"] = r.inliers;
      j["T_a_b"] = row_major(r.T_a_b.matrix());
      j["inlier_rmse"] = r.inlier_rmse;
      j["estimator"] = cfg.pose.estimator;
      j["overlap"] = r.overlap;  // consensus: share of B's key-points on A's under the pose; -1 with RANSAC
      j["ground_applied"] = r.ground_applied;  // the pose's roll, pitch and z from the ground (pose.ground)
      j["ground_cells"] = r.ground_cells;
      j["keypoints_a"] = r.keypoints_a.size();
      j["keypoints_b"] = r.keypoints_b.size();
      j["sinkhorn_log_domain"] = r.sinkhorn_log_domain;
      j["weights"] = weights;
      j["elevation_correction_deg"] = elevation_correction;
      j["timings_ms"] = {{"keypoints", t.keypoints}, {"pillars", t.pillars}, {"network", t.network},
                         {"sinkhorn", t.sinkhorn}, {"matching", t.matching}, {"pose", t.pose}, {"total", t.total}};
      nlohmann::json list = nlohmann::json::array();
      for (std::size_t k = 0; k < r.matches.size(); ++k)
        list.push_back({{"a", r.matches[k].a}, {"b", r.matches[k].b}, {"confidence", r.matches[k].confidence},
                        {"inlier", k < r.inlier.size() && r.inlier[k]}});
      j["match_list"] = list;
      if (gt) j["correct_matches"] = sp::correct_matches(r, *gt, cfg.svg.correct_distance);
      sp::write_text_file(json_path, j.dump(2) + "\n");
    }
    if (!svg_path.empty()) sp::write_text_file(svg_path, sp::match_svg(a, b, r, gt, cfg.svg));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_match: %s\n", e.what());
    return 1;
  }
}
