// sp_eval: the KITTI devkit odometry metric (t_rel, r_rel on 100-800 m segments), ATE and RPE, the
// devkit's per-segment error file, and plots.
//   sp_eval --gt GT.txt --result RES.txt [--frames FRAMES.txt] [--format auto|kitti|tum] [--json OUT.json]
//           [--plots DIR] [--map MAP.pcd] [--errors FILE]
// Pose files are in the KITTI devkit's format or TUM's (detected by their columns, or --format for results).
// Several --gt / --result (/ --frames) pairs are pooled like the devkit pools sequences.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/cloud_file.hpp"
#include "evaluation/evaluate.hpp"
#include "evaluation/plots.hpp"

int main(int argc, char** argv) {
  CLI::App app{"KITTI odometry evaluation (devkit metric, ATE, RPE, plots)"};
  std::vector<std::string> gt, result, frames;
  std::string json, plots, errors, format = "auto", map;
  int step = 10;
  app.add_option("--gt", gt, "ground-truth pose file(s), KITTI format")->required()->check(CLI::ExistingFile);
  app.add_option("--result", result, "estimated pose file(s), one line per evaluated frame")->required()->check(CLI::ExistingFile);
  app.add_option("--frames", frames, "NN_frames.txt of sp_odom: original frame of each result line")->check(CLI::ExistingFile);
  app.add_option("--json", json, "write the numbers as JSON");
  app.add_option("--plots", plots, "write trajectory and error plots (SVG + index.html) into this directory");
  app.add_option("--map", map, "with --plots: a map of the run (sp_odom --save-map) drawn under the trajectories "
                 "(map.png, map.svg)")->check(CLI::ExistingFile);
  app.add_option("--errors", errors, "write the devkit's per-segment errors (first_frame r_err t_err len speed)");
  app.add_option("--format", format, "format of the result files: kitti, tum, or auto (detected by the columns)")
      ->check(CLI::IsMember({"auto", "kitti", "tum"}));
  app.add_option("--step", step, "a segment starts every STEP evaluated frames (devkit: 10)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    if (gt.size() != result.size()) throw sp::Error("give as many --gt as --result files");
    if (!frames.empty() && frames.size() != result.size()) throw sp::Error("give one --frames file per --result file");
    const std::optional<sp::PoseFormat> result_format =
        format == "auto" ? std::nullopt : std::optional(sp::pose_format_from_name(format));
    if (!map.empty() && plots.empty()) throw sp::Error("--map draws into the plots: give --plots DIR too");
    const sp::PointCloud map_points = map.empty() ? sp::PointCloud{} : sp::read_cloud(map);
    sp::KittiMetricConfig cfg;
    cfg.step_size = step;
    std::vector<sp::Evaluation> evals;
    std::vector<sp::SegmentError> pooled;
    for (std::size_t k = 0; k < gt.size(); ++k) {
      const auto in = sp::load_evaluation_input(gt[k], result[k], frames.empty() ? "" : frames[k], result_format);
      evals.push_back(sp::evaluate(in, cfg));
      pooled.insert(pooled.end(), evals.back().segments.begin(), evals.back().segments.end());
      if (gt.size() > 1) std::printf("== %s\n", result[k].c_str());
      std::fputs(sp::evaluation_summary(evals.back()).c_str(), stdout);
      if (!plots.empty()) {
        const std::string dir = gt.size() > 1 ? (std::filesystem::path(plots) / std::filesystem::path(result[k]).stem()).string() : plots;
        sp::write_evaluation_plots(dir, std::filesystem::path(result[k]).filename().string(), in.gt, in.result,
                                   evals.back().segments, cfg, map.empty() ? nullptr : &map_points);
      }
    }
    const sp::KittiSummary all = sp::summarize(pooled, cfg);
    if (gt.size() > 1)
      std::printf("== pooled over %zu sequences: t_rel %.4f %%   r_rel %.4f deg/100m   (%d segments)\n", gt.size(),
                  all.t_rel, all.r_rel, all.segments);
    if (!errors.empty()) sp::write_segment_errors(errors, pooled);
    if (!json.empty()) {
      nlohmann::json j = nlohmann::json::parse(sp::evaluation_json(evals.front()));
      if (gt.size() > 1) {
        j = nlohmann::json::object();
        for (std::size_t k = 0; k < evals.size(); ++k) {
          auto one = nlohmann::json::parse(sp::evaluation_json(evals[k]));
          one["result"] = result[k];
          j["sequences"].push_back(one);
        }
      }
      j["t_rel"] = all.t_rel;
      j["r_rel"] = all.r_rel;
      j["segments"] = all.segments;
      sp::write_text_file(json, j.dump(2) + "\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_eval: error: %s\n", e.what());
    return 1;
  }
}
