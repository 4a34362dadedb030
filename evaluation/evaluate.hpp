#pragma once
// One evaluation of a result file against ground truth, as sp_eval runs it: frame selection (frame-skip
// results), the KITTI metric, ATE / RPE, and the outputs (JSON, devkit error file, plots).
#include <optional>
#include <string>
#include <vector>

#include "data/kitti_io.hpp"
#include "evaluation/kitti_metric.hpp"
#include "evaluation/trajectory_metrics.hpp"

namespace sp {

struct EvaluationInput {
  std::vector<Pose> gt;       // ground truth of the evaluated frames
  std::vector<Pose> result;   // one pose per evaluated frame
  std::vector<std::size_t> frames;  // original frame index of each (0..n-1 without frame skipping)
  int delta = 1;              // frame step of the result (1 without frame skipping)
};

// Loads the files, each in the KITTI devkit's or TUM's format (data/kitti_io.hpp; the ground truth's
// detected, the result's `result_format` or detected when absent). With a frames file the ground truth is
// taken at those frames; the frame step must be constant (sp_odom --skip D). Without one, a TUM result
// against TUM ground truth is associated by time stamp (each within max_stamp_gap_s of a ground-truth
// stamp, as evo associates), and otherwise line by line. Throws sp::Error naming the file on any mismatch.
EvaluationInput load_evaluation_input(const std::string& gt_file, const std::string& result_file,
                                      const std::string& frames_file = "",
                                      std::optional<PoseFormat> result_format = std::nullopt,
                                      double max_stamp_gap_s = 0.01);

struct Evaluation {
  std::vector<SegmentError> segments;
  KittiSummary kitti;
  AteResult ate;
  RpeResult rpe;
  int frames = 0, delta = 1;
  double path_length = 0;
};

// Segments start every `step_size` evaluated frames (devkit: 10); speeds use 0.1 s x delta per step.
Evaluation evaluate(const EvaluationInput& in, KittiMetricConfig config = {});

std::string evaluation_json(const Evaluation& e);        // top-level t_rel, r_rel, segments, ...
std::string evaluation_summary(const Evaluation& e);     // readable text
// The devkit's per-segment error file: "first_frame r_err t_err len speed" a line.
void write_segment_errors(const std::string& path, const std::vector<SegmentError>& errors);

}  // namespace sp
