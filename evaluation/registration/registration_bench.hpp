#pragma once
// The registration benchmark runner (the paper's Table 1): pairs by the DeepVCP protocol on the test
// sequences, every method on every pair, results appended to a CSV as they are produced (a rerun skips
// the pairs already there), and the table in the paper's layout.
#include <string>
#include <vector>

#include "evaluation/registration/registration_method.hpp"
#include "evaluation/registration_protocol.hpp"

namespace sp {

struct RegistrationBenchConfig {
  std::vector<double> sequences = {8, 9, 10};  // KITTI's registration test sequences
  int source_step = 30;
  double target_radius = 5.0;
  int skip_first = 0;           // frames dropped at the start of each sequence (the paper: 500 of real 08)
  int max_pairs = 0;            // 0: all pairs; else an even subsample of that many per sequence
  RegistrationMethodsConfig methods;

  template <class V>
  void visit(V& v) {
    v("sequences", sequences, {0, 99});
    v("source_step", source_step, {1, 100000});
    v("target_radius", target_radius, {0.01, 1000});
    v("skip_first", skip_first, {0, 1000000});
    v("max_pairs", max_pairs, {0, 100000000});
    v.section("methods", methods);
  }
};

struct BenchRow {
  std::string method, label;
  RegistrationSummary summary;
};

std::vector<BenchRow> run_registration_bench(const std::string& kitti_root, const std::vector<std::string>& methods,
                                             const RegistrationBenchConfig& config, const std::string& csv_path,
                                             int threads = 1, bool progress = true);

// Markdown in the paper's layout; with `paper_rows` the paper's real-KITTI figures follow, labelled.
std::string registration_table_markdown(const std::vector<BenchRow>& rows, bool paper_rows = true);

}  // namespace sp
