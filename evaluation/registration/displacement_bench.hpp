#pragma once
// Registration by true displacement: pairs of one sequence with (pseudo) ground truth,
// binned by the distance between the two scans' positions (0-2, 2-4, ... m), every method on every pair
// from identity, and for each key-point selector the number of true counterparts under the true motion.
// This measures the matcher where it fails: the paper's Table 1 protocol (registration_bench.hpp) keeps
// targets within 5 m of the source, odometry with skipped frames needs 10-15 m.
#include <string>
#include <vector>

#include "common/pose.hpp"
#include "evaluation/registration/pseudo_ground_truth.hpp"
#include "evaluation/registration/registration_method.hpp"
#include "matcher/matcher_config.hpp"

namespace sp {

struct DisplacementBenchConfig {
  double bin_width = 2.0;          // m; the bins 0-2, 2-4, ...
  double max_displacement = 16.0;  // m; pairs farther apart are not drawn (delta 5 on KITTI 01 is ~12 m)
  int pairs_per_bin = 12;          // even subsample of each bin's pairs (all when fewer)
  double success_translation = 2.0;  // m;   the paper's recall thresholds (Table 1)
  double success_rotation = 5.0;     // deg
  double counterpart_distance = 0.1;  // m; mutual nearest neighbours closer than this: the paper's training label
  double near_distance = 0.3;         // m; "any within": how many a looser label would still call the same spot
  // Reference of a drive without ground truth: each pair's pose refined directly by GICP from the reference
  // (sp_pseudo_gt's refinement settings), since chained poses drift by centimetres over 20 steps, which is
  // the size of the counterpart threshold. A refinement moving the pair by more than max_refine_change is
  // rejected (the reference stays).
  bool refine_reference = false;
  BaselineConfig refine = pair_refinement_config();
  double max_refine_change = 0.3;  // m

  template <class V>
  void visit(V& v) {
    v("bin_width", bin_width, {0.01, 1000});
    v("max_displacement", max_displacement, {0.01, 10000});
    v("pairs_per_bin", pairs_per_bin, {1, 1000000});
    v("success_translation", success_translation, {0, 1000});
    v("success_rotation", success_rotation, {0, 180});
    v("counterpart_distance", counterpart_distance, {0.001, 100});
    v("near_distance", near_distance, {0.001, 100});
    v("refine_reference", refine_reference);
    v.section("refine", refine);
    v("max_refine_change", max_refine_change, {0, 100});
  }
};

struct DisplacementPair {
  std::size_t source, target;
  double displacement;  // m, |t_target - t_source|
  int bin;
};

// Every pair source < target with displacement < max_displacement, binned; then per bin an even subsample
// of pairs_per_bin (deterministic), ordered by bin then source.
std::vector<DisplacementPair> select_displacement_pairs(const std::vector<Pose>& poses, const DisplacementBenchConfig& cfg);

// True counterparts of a's key-points in b under T_a_b (maps b into a).
struct Counterparts {
  int mutual = 0;  // mutual nearest neighbours closer than counterpart_distance
  int near = 0;    // key-points of a with any of b within near_distance
};
Counterparts count_counterparts(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, const Pose& T_a_b,
                                const DisplacementBenchConfig& cfg);

struct BinStats {  // one method (or selector) in one bin
  int pairs = 0, success = 0, refused = 0;
  double rot_mean_deg = 0, trans_mean_m = 0;  // over the successful pairs
  double time_mean_ms = 0;
  double mutual_mean = 0, near_mean = 0, keypoints_mean = 0;  // selectors only
};

struct DisplacementReport {
  double counterpart_distance = 0.1, near_distance = 0.3;  // m, of the run
  int refined = 0, refine_rejected = 0;  // refine_reference: pairs whose reference was refined / kept
  double refine_change_mean = 0;         // m, mean translation change of the refined ones
  std::vector<std::string> bins;                 // "0-2", ...
  std::vector<int> bin_pairs;                    // pairs drawn a bin
  std::vector<std::string> methods, selectors;   // row names
  std::vector<std::vector<BinStats>> method_bins;    // [method][bin]
  std::vector<std::vector<BinStats>> selector_bins;  // [selector][bin]
};

// `poses`: LiDAR frame i in the sequence's frame (ground truth, or a reference such as KISS-ICP or
// sp_pseudo_gt). `selectors`: key-point selector names (matcher/keypoints.hpp) whose counterparts are
// counted, with the rest of methods_cfg.matcher.keypoints. `csv_path` (optional): one line a pair and method.
DisplacementReport run_displacement_bench(const std::string& root, const std::string& seq, const std::vector<Pose>& poses,
                                          const std::vector<std::string>& methods,
                                          const std::vector<std::string>& selectors,
                                          const RegistrationMethodsConfig& methods_cfg,
                                          const DisplacementBenchConfig& cfg, const std::string& csv_path = "",
                                          int threads = 1, bool progress = true);

std::string displacement_report_markdown(const DisplacementReport& r);
std::string displacement_report_json(const DisplacementReport& r);

}  // namespace sp
