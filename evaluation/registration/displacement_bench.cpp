#include "evaluation/registration/displacement_bench.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/error.hpp"
#include "common/progress.hpp"
#include "common/timing.hpp"
#include "data/frames.hpp"
#include "data/sequence.hpp"
#include "evaluation/registration_protocol.hpp"
#include "matcher/analysis/ground_truth.hpp"
#include "matcher/keypoint_selector.hpp"
#include "matcher/keypoints.hpp"

namespace sp {

std::vector<DisplacementPair> select_displacement_pairs(const std::vector<Pose>& poses, const DisplacementBenchConfig& cfg) {
  const int nbins = std::max(1, int(std::ceil(cfg.max_displacement / cfg.bin_width - 1e-9)));
  std::vector<std::vector<DisplacementPair>> bins(static_cast<std::size_t>(nbins));
  for (std::size_t s = 0; s < poses.size(); ++s)
    for (std::size_t t = s + 1; t < poses.size(); ++t) {
      const double d = (poses[t].translation() - poses[s].translation()).norm();
      if (d >= cfg.max_displacement) continue;
      const int b = std::min(nbins - 1, int(d / cfg.bin_width));
      bins[std::size_t(b)].push_back({s, t, d, b});
    }
  std::vector<DisplacementPair> out;
  for (auto& bin : bins) {
    const std::size_t n = bin.size(), k = std::min<std::size_t>(n, static_cast<std::size_t>(cfg.pairs_per_bin));
    // Even over the bin's pairs in (source, target) order, so that the sources spread over the sequence.
    for (std::size_t i = 0; i < k; ++i) out.push_back(bin[(2 * i + 1) * n / (2 * k)]);
  }
  return out;
}

Counterparts count_counterparts(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, const Pose& T_a_b,
                                const DisplacementBenchConfig& cfg) {
  Counterparts c;
  if (a.cols() == 0 || b.cols() == 0) return c;
  GroundTruthConfig g;
  g.match_distance = cfg.counterpart_distance;
  g.unmatched_distance = std::max(cfg.counterpart_distance, cfg.near_distance);
  c.mutual = int(label_ground_truth(a, b, T_a_b, g).matches.size());
  c.near = int(std::lround(keypoint_repeatability(a, b, T_a_b, cfg.near_distance) * double(a.cols())));
  return c;
}

namespace {

struct PairRecord {
  bool ok = false;
  double rot = 0, trans = 0, ms = 0;
};

struct SelectorRecord {
  Counterparts c;
  int keypoints = 0;
};

BinStats method_stats(const std::vector<PairRecord>& recs, const DisplacementBenchConfig& cfg) {
  BinStats s;
  s.pairs = int(recs.size());
  for (const auto& r : recs) {
    s.time_mean_ms += r.ms;
    if (!r.ok) {
      ++s.refused;
      continue;
    }
    if (r.trans < cfg.success_translation && r.rot < cfg.success_rotation) {
      ++s.success;
      s.rot_mean_deg += r.rot, s.trans_mean_m += r.trans;
    }
  }
  if (s.success) s.rot_mean_deg /= s.success, s.trans_mean_m /= s.success;
  if (s.pairs) s.time_mean_ms /= s.pairs;
  return s;
}

BinStats selector_stats(const std::vector<SelectorRecord>& recs) {
  BinStats s;
  s.pairs = int(recs.size());
  for (const auto& r : recs) s.mutual_mean += r.c.mutual, s.near_mean += r.c.near, s.keypoints_mean += r.keypoints;
  if (s.pairs) s.mutual_mean /= s.pairs, s.near_mean /= s.pairs, s.keypoints_mean /= s.pairs;
  return s;
}

std::string bin_name(int b, double w) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g-%g", b * w, (b + 1) * w);
  return buf;
}

}  // namespace

DisplacementReport run_displacement_bench(const std::string& root, const std::string& seq_id, const std::vector<Pose>& poses,
                                          const std::vector<std::string>& methods, const std::vector<std::string>& selectors,
                                          const RegistrationMethodsConfig& mcfg, const DisplacementBenchConfig& cfg,
                                          const std::string& csv_path, int threads, bool progress) {
  for (const auto& m : methods) make_registration_method(m, mcfg);  // fail early on a bad name or weight file
  std::vector<KeypointConfig> kcfg;
  for (const auto& s : selectors) {
    KeypointConfig k = mcfg.matcher.keypoints;
    k.selector = s;
    validate_keypoint_config(k);
    kcfg.push_back(k);
  }
  KittiSequence seq(root, seq_id, BinFormat::xyzi, PoseSource::exact);  // the method, not the reference
  if (poses.size() != seq.size())
    throw Error("sequence " + seq_id + " under " + root + " has " + std::to_string(seq.size()) + " scans but " +
                std::to_string(poses.size()) + " poses");
  const std::vector<DisplacementPair> pairs = select_displacement_pairs(poses, cfg);
  const int nbins = std::max(1, int(std::ceil(cfg.max_displacement / cfg.bin_width - 1e-9)));

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) throw Error(csv_path + ": cannot write");
    csv << "sequence,source,target,displacement_m,bin,method,ok,rot_err_deg,trans_err_m,runtime_ms,mutual,near,keypoints\n";
  }
  std::vector<std::vector<std::vector<PairRecord>>> mrec(methods.size(), std::vector<std::vector<PairRecord>>(std::size_t(nbins)));
  std::vector<std::vector<std::vector<SelectorRecord>>> srec(selectors.size(),
                                                              std::vector<std::vector<SelectorRecord>>(std::size_t(nbins)));
  int refined = 0, rejected = 0;
  double change_sum = 0;
  ProgressBar bar("by displacement " + seq_id, pairs.size(), progress);
  std::size_t finished = 0;
#pragma omp parallel num_threads(std::max(1, threads))
  {
    std::vector<std::unique_ptr<RegistrationMethod>> mine;
    for (const auto& m : methods) mine.push_back(make_registration_method(m, mcfg));
#pragma omp for schedule(dynamic, 1)
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const DisplacementPair& p = pairs[k];
      PointCloud a = seq.cloud(p.source), b = seq.cloud(p.target);
      correct_elevation(a, mcfg.elevation_correction_deg);
      correct_elevation(b, mcfg.elevation_correction_deg);
      Pose T_gt = relative_pose(poses[p.source], poses[p.target]);
      if (cfg.refine_reference) {
        const RegistrationOutput r = pcl_align("gicp", cfg.refine, a, b, T_gt);
        const double change = (r.T_source_target.translation() - T_gt.translation()).norm();
        const bool take = r.ok && change <= cfg.max_refine_change;
        if (take) T_gt = r.T_source_target;
#pragma omp critical(sp_disp_results)
        {
          if (take) ++refined, change_sum += change;
          else ++rejected;
        }
      }
      std::vector<std::string> lines;
      char line[320];
      for (std::size_t si = 0; si < selectors.size(); ++si) {
        const Keypoints ka = select_keypoints(a, kcfg[si]), kb = select_keypoints(b, kcfg[si]);
        SelectorRecord r{count_counterparts(ka.xyz, kb.xyz, T_gt, cfg), ka.size()};
#pragma omp critical(sp_disp_results)
        srec[si][std::size_t(p.bin)].push_back(r);
        std::snprintf(line, sizeof line, "%s,%zu,%zu,%.3f,%d,keypoints:%s,,,,,%d,%d,%d\n", seq_id.c_str(), p.source,
                      p.target, p.displacement, p.bin, selectors[si].c_str(), r.c.mutual, r.c.near, r.keypoints);
        lines.push_back(line);
      }
      for (std::size_t mi = 0; mi < methods.size(); ++mi) {
        Stopwatch sw;
        const RegistrationOutput out = mine[mi]->align(a, b);
        PairRecord r;
        r.ms = sw.elapsed_ms();
        r.ok = out.ok;
        if (out.ok) {
          r.rot = rotation_error_chordal(out.T_source_target.linear(), T_gt.linear()) * 180.0 / M_PI;
          r.trans = (out.T_source_target.translation() - T_gt.translation()).norm();
        }
#pragma omp critical(sp_disp_results)
        mrec[mi][std::size_t(p.bin)].push_back(r);
        std::snprintf(line, sizeof line, "%s,%zu,%zu,%.3f,%d,%s,%d,%.6f,%.6f,%.3f,,,\n", seq_id.c_str(), p.source, p.target,
                      p.displacement, p.bin, methods[mi].c_str(), int(r.ok), r.rot, r.trans, r.ms);
        lines.push_back(line);
      }
#pragma omp critical(sp_disp_csv)
      {
        if (csv.is_open()) {
          for (const auto& l : lines) csv << l;
          csv << std::flush;
        }
        bar.update(++finished);
      }
    }
  }
  bar.finish();

  DisplacementReport rep;
  rep.counterpart_distance = cfg.counterpart_distance, rep.near_distance = cfg.near_distance;
  rep.refined = refined, rep.refine_rejected = rejected, rep.refine_change_mean = refined ? change_sum / refined : 0.0;
  rep.methods = methods;
  rep.selectors = selectors;
  for (int b = 0; b < nbins; ++b) {
    rep.bins.push_back(bin_name(b, cfg.bin_width));
    int n = 0;
    for (const auto& p : pairs) n += p.bin == b;
    rep.bin_pairs.push_back(n);
  }
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    rep.method_bins.emplace_back();
    for (const auto& recs : mrec[mi]) rep.method_bins.back().push_back(method_stats(recs, cfg));
  }
  for (std::size_t si = 0; si < selectors.size(); ++si) {
    rep.selector_bins.emplace_back();
    for (const auto& recs : srec[si]) rep.selector_bins.back().push_back(selector_stats(recs));
  }
  return rep;
}

std::string displacement_report_markdown(const DisplacementReport& r) {
  std::string o;
  if (r.refined + r.refine_rejected > 0) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "Reference refined pair by pair by GICP: %d pairs (mean change %.3f m), %d kept the given poses\n\n",
                  r.refined, r.refine_change_mean, r.refine_rejected);
    o += line;
  }
  auto header = [&](const char* first) {
    o += std::string("| ") + first + " |";
    for (std::size_t b = 0; b < r.bins.size(); ++b) o += " " + r.bins[b] + " m (" + std::to_string(r.bin_pairs[b]) + ") |";
    o += "\n|---|";
    for (std::size_t b = 0; b < r.bins.size(); ++b) o += "---|";
    o += "\n";
  };
  char buf[96];
  if (!r.selectors.empty()) {
    std::snprintf(buf, sizeof buf, "%g m / any within %g m", r.counterpart_distance, r.near_distance);
    o += "True key-point counterparts a pair under the reference motion: mutual nearest neighbours < " + std::string(buf) +
         " (mean key-points a scan)\n\n";
    header("key-points");
    for (std::size_t s = 0; s < r.selectors.size(); ++s) {
      o += "| " + r.selectors[s] + " |";
      for (const auto& st : r.selector_bins[s]) {
        if (st.pairs) std::snprintf(buf, sizeof buf, " %.1f / %.1f (%.0f) |", st.mutual_mean, st.near_mean, st.keypoints_mean);
        else std::snprintf(buf, sizeof buf, " - |");
        o += buf;
      }
      o += "\n";
    }
    o += "\n";
  }
  if (!r.methods.empty()) {
    o += "Registration from identity: success (status ok, < 2 m and < 5 deg) / pairs, refused; mean rotation [deg] / "
         "translation [m] over the successful pairs\n\n";
    header("method");
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      o += "| " + r.methods[m] + " |";
      for (const auto& st : r.method_bins[m]) {
        if (!st.pairs) {
          o += " - |";
          continue;
        }
        std::snprintf(buf, sizeof buf, " %d/%d, %d ref.", st.success, st.pairs, st.refused);
        o += buf;
        if (st.success) std::snprintf(buf, sizeof buf, "; %.2f / %.2f |", st.rot_mean_deg, st.trans_mean_m);
        else std::snprintf(buf, sizeof buf, " |");
        o += buf;
      }
      o += "\n";
    }
  }
  return o;
}

std::string displacement_report_json(const DisplacementReport& r) {
  nlohmann::json j;
  j["bins"] = r.bins;
  j["counterpart_distance_m"] = r.counterpart_distance;
  j["near_distance_m"] = r.near_distance;
  j["reference_refined"] = r.refined;
  j["reference_refine_rejected"] = r.refine_rejected;
  j["reference_refine_change_mean_m"] = r.refine_change_mean;
  j["bin_pairs"] = r.bin_pairs;
  for (std::size_t m = 0; m < r.methods.size(); ++m)
    for (const auto& st : r.method_bins[m])
      j["methods"][r.methods[m]].push_back({{"pairs", st.pairs},
                                            {"success", st.success},
                                            {"success_rate", st.pairs ? double(st.success) / st.pairs : 0.0},
                                            {"refused", st.refused},
                                            {"rot_mean_deg", st.rot_mean_deg},
                                            {"trans_mean_m", st.trans_mean_m},
                                            {"time_mean_ms", st.time_mean_ms}});
  for (std::size_t s = 0; s < r.selectors.size(); ++s)
    for (const auto& st : r.selector_bins[s])
      j["keypoints"][r.selectors[s]].push_back({{"pairs", st.pairs},
                                                {"mutual_mean", st.mutual_mean},
                                                {"near_mean", st.near_mean},
                                                {"keypoints_mean", st.keypoints_mean}});
  return j.dump(2) + "\n";
}

}  // namespace sp
