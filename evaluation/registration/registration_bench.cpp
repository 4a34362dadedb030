#include "evaluation/registration/registration_bench.hpp"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "common/error.hpp"
#include "common/progress.hpp"
#include "common/timing.hpp"
#include "data/frames.hpp"
#include "data/sequence.hpp"

namespace sp {
namespace {

std::string seq_id(double s) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%02d", int(s));
  return buf;
}

using Key = std::tuple<std::string, std::string, std::size_t, std::size_t>;  // method, seq, source, target

// Results already in the CSV (a resumed run keeps them).
std::map<Key, PairResult> read_done(const std::string& csv) {
  std::map<Key, PairResult> done;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream is(line);
    std::string method, seq, f;
    std::vector<std::string> v;
    while (std::getline(is, f, ',')) v.push_back(f);
    if (v.size() != 8) continue;  // a line cut by an interruption
    PairResult r;
    r.ok = v[4] == "1";
    r.rotation_error_deg = std::stod(v[5]);
    r.translation_error_m = std::stod(v[6]);
    r.runtime_ms = std::stod(v[7]);
    done[{v[0], v[1], std::stoul(v[2]), std::stoul(v[3])}] = r;
  }
  return done;
}

}  // namespace

std::vector<BenchRow> run_registration_bench(const std::string& root, const std::vector<std::string>& methods,
                                             const RegistrationBenchConfig& cfg, const std::string& csv_path,
                                             int threads, bool progress) {
  for (const auto& m : methods) make_registration_method(m, cfg.methods);  // fail early on a bad name
  std::map<Key, PairResult> done = read_done(csv_path);
  const bool fresh = !std::filesystem::exists(csv_path);
  std::ofstream csv(csv_path, std::ios::app);
  if (!csv) throw Error(csv_path + ": cannot write");
  if (fresh) csv << "method,sequence,source,target,ok,rot_err_deg,trans_err_m,runtime_ms\n" << std::flush;

  std::map<std::string, std::vector<PairResult>> results;
  for (double s : cfg.sequences) {
    const std::string id = seq_id(s);
    KittiSequence seq(root, id, BinFormat::xyzi, PoseSource::exact);  // the method, not the reference
    if (!seq.has_ground_truth()) throw Error("sequence " + id + " under " + root + " has no ground truth");
    std::vector<Pose> gt;
    for (std::size_t i = 0; i < seq.size(); ++i) gt.push_back(seq.gt_lidar(i));
    std::vector<RegistrationPair> pairs =
        select_registration_pairs(gt, std::size_t(cfg.source_step), cfg.target_radius, std::size_t(cfg.skip_first));
    if (cfg.max_pairs > 0 && int(pairs.size()) > cfg.max_pairs) {  // an even subsample
      std::vector<RegistrationPair> sub;
      for (int k = 0; k < cfg.max_pairs; ++k) sub.push_back(pairs[std::size_t(double(k) * pairs.size() / cfg.max_pairs)]);
      pairs = std::move(sub);
    }
    ProgressBar bar("registration " + id, pairs.size() * methods.size(), progress);
    std::size_t finished = 0;
#pragma omp parallel num_threads(std::max(1, threads))
    {
      std::vector<std::unique_ptr<RegistrationMethod>> mine;
      for (const auto& m : methods) mine.push_back(make_registration_method(m, cfg.methods));
#pragma omp for schedule(dynamic, 1)
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        const auto [src, tgt] = pairs[k];
        PointCloud a, b;
        bool loaded = false;
        for (std::size_t mi = 0; mi < methods.size(); ++mi) {
          const Key key{methods[mi], id, src, tgt};
          PairResult r;
          bool have = false;
#pragma omp critical(sp_bench_done)
          {
            auto it = done.find(key);
            if (it != done.end()) r = it->second, have = true;
          }
          if (!have) {
            if (!loaded) {
              a = seq.cloud(src), b = seq.cloud(tgt), loaded = true;
              correct_elevation(a, cfg.methods.elevation_correction_deg);
              correct_elevation(b, cfg.methods.elevation_correction_deg);
            }
            const Pose T_gt = relative_pose(gt[src], gt[tgt]);
            Stopwatch sw;
            const RegistrationOutput out = mine[mi]->align(a, b);
            r.runtime_ms = sw.elapsed_ms();
            r.ok = out.ok;
            if (out.ok) {
              r.rotation_error_deg = rotation_error_chordal(out.T_source_target.linear(), T_gt.linear()) * 180.0 / M_PI;
              r.translation_error_m = (out.T_source_target.translation() - T_gt.translation()).norm();
            }
#pragma omp critical(sp_bench_csv)
            {
              char line[200];
              std::snprintf(line, sizeof line, "%s,%s,%zu,%zu,%d,%.6f,%.6f,%.3f\n", methods[mi].c_str(), id.c_str(), src,
                            tgt, int(r.ok), r.rotation_error_deg, r.translation_error_m, r.runtime_ms);
              csv << line << std::flush;
            }
          }
#pragma omp critical(sp_bench_results)
          {
            results[methods[mi]].push_back(r);
            bar.update(++finished);
          }
        }
      }
    }
    bar.finish();
  }
  std::vector<BenchRow> rows;
  for (const auto& m : methods)
    rows.push_back({m, make_registration_method(m, cfg.methods)->label(), summarize_registration(results[m])});
  return rows;
}

std::string registration_table_markdown(const std::vector<BenchRow>& rows, bool paper_rows) {
  std::string o =
      "| Method | Angular error mean / max [deg] | Translation error mean / max [m] | Time per pair [s] | "
      "Recall (2 m, 5 deg) | Pairs |\n|---|---|---|---|---|---|\n";
  char buf[300];
  for (const auto& r : rows) {
    const auto& s = r.summary;
    std::snprintf(buf, sizeof buf, "| ours: %s | %.3f / %.3f | %.3f / %.3f | %.3f | %.1f %% | %d%s |\n", r.label.c_str(),
                  s.rot_mean, s.rot_max, s.trans_mean, s.trans_max, s.time_mean_ms / 1000.0, 100.0 * s.recall, s.pairs,
                  s.refused ? (" (" + std::to_string(s.refused) + " refused)").c_str() : "");
    o += buf;
  }
  if (paper_rows) {
    // The paper's Table 1, measured on real KITTI 08-10 (../shared/reference/kitti.md).
    struct P {
      const char* name;
      double rm, rx, tm, tx, time;
    };
    const P paper[] = {{"ICP point-to-point", 0.139, 1.176, 0.089, 2.017, 8.17}, {"ICP point-to-plane", 0.084, 1.693, 0.065, 2.050, 2.92},
                       {"GICP", 0.067, 0.375, 0.065, 2.045, 6.92},               {"NDT-P2D", 0.101, 4.369, 0.071, 2.000, 8.73},
                       {"DeepVCP", 0.164, 1.212, 0.071, 0.482, 2.3},             {"D3Feat", 0.110, 1.819, 0.087, 0.734, 0.43},
                       {"StickyPillars", 0.109, 1.439, 0.073, 1.451, 0.12}};
    for (const auto& p : paper) {
      std::snprintf(buf, sizeof buf, "| paper (real KITTI): %s | %.3f / %.3f | %.3f / %.3f | %.2f | - | - |\n", p.name, p.rm,
                    p.rx, p.tm, p.tx, p.time);
      o += buf;
    }
  }
  return o;
}

}  // namespace sp
