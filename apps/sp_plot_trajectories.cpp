// sp_plot_trajectories: top-down trajectories (camera x-z, like the devkit and the paper's Figure 4) of
// several estimates against ground truth, as one SVG.
//   sp_plot_trajectories --gt GT.txt --result A.txt [--frames A_frames.txt] --label A [--result B.txt ...]
//                        --output OUT.svg [--title T]
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/config.hpp"
#include "common/error.hpp"
#include "data/kitti_io.hpp"
#include "evaluation/plots.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Trajectory plot: estimates against ground truth"};
  std::string gt, output, title = "Trajectories";
  std::vector<std::string> results, frames, labels;
  app.add_option("--gt", gt, "ground-truth poses (KITTI format)")->required()->check(CLI::ExistingFile);
  app.add_option("--result", results, "estimated poses")->required()->check(CLI::ExistingFile);
  app.add_option("--frames", frames, "frames file of each result (sp_odom's NN_frames.txt)")->check(CLI::ExistingFile);
  app.add_option("--label", labels, "legend label of each result");
  app.add_option("--output", output, "SVG to write")->required();
  app.add_option("--title", title, "plot title");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!frames.empty() && frames.size() != results.size()) throw sp::Error("give one --frames per --result (or none)");
    const auto gt_poses = sp::read_poses(gt);
    std::vector<sp::PlotSeries> series = {sp::trajectory_series("Ground Truth", "#000000", gt_poses)};
    series.front().dashed = true;
    for (std::size_t k = 0; k < results.size(); ++k) {
      const auto poses = sp::read_poses(results[k]);
      if (!frames.empty() && sp::read_frame_indices(frames[k]).size() != poses.size())
        throw sp::Error(frames[k] + ": frame count differs from " + results[k]);
      series.push_back(sp::trajectory_series(k < labels.size() ? labels[k] : results[k], sp::series_color(k), poses));
    }
    sp::write_text_file(output, sp::trajectory_svg(title, series));
    std::printf("wrote %s\n", output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sp_plot_trajectories: error: %s\n", e.what());
    return 1;
  }
}
