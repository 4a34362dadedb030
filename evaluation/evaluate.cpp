#include "evaluation/evaluate.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/error.hpp"
#include "data/kitti_io.hpp"

namespace sp {

namespace {

StampedPoses read_trajectory(const std::string& path, std::optional<PoseFormat> format) {
  if ((format ? *format : detect_pose_format(path)) == PoseFormat::tum) return read_tum_poses(path);
  return {{}, read_poses(path)};
}

// The ground-truth index of each result stamp: the nearest stamp, within max_gap seconds.
std::vector<std::size_t> associate_by_time(const std::vector<double>& gt_times, const std::string& gt_file,
                                           const std::vector<double>& times, const std::string& result_file,
                                           double max_gap) {
  std::vector<std::size_t> frames;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto it = std::lower_bound(gt_times.begin(), gt_times.end(), times[k]);
    std::size_t best = gt_times.size();
    if (it != gt_times.end()) best = std::size_t(it - gt_times.begin());
    if (it != gt_times.begin() && (best == gt_times.size() || times[k] - *(it - 1) < *it - times[k])) best -= 1;
    if (best == gt_times.size() || std::abs(gt_times[best] - times[k]) > max_gap)
      throw Error(result_file + ": pose " + std::to_string(k + 1) + " at t = " + std::to_string(times[k]) +
                  " s has no ground-truth stamp in " + gt_file + " within " + std::to_string(max_gap) + " s");
    if (!frames.empty() && best <= frames.back())
      throw Error(result_file + ": pose " + std::to_string(k + 1) + " at t = " + std::to_string(times[k]) +
                  " s: time stamps must increase");
    frames.push_back(best);
  }
  return frames;
}

}  // namespace

EvaluationInput load_evaluation_input(const std::string& gt_file, const std::string& result_file,
                                      const std::string& frames_file, std::optional<PoseFormat> result_format,
                                      double max_stamp_gap_s) {
  EvaluationInput in;
  const StampedPoses gt = read_trajectory(gt_file, std::nullopt);
  const std::vector<Pose>& gt_all = gt.poses;
  const StampedPoses result = read_trajectory(result_file, result_format);
  in.result = result.poses;
  const bool by_time = frames_file.empty() && !gt.times.empty() && !result.times.empty();
  if (frames_file.empty() && !by_time) {
    if (gt_all.size() != in.result.size())
      throw Error(result_file + ": " + std::to_string(in.result.size()) + " poses but " + gt_file + " has " +
                  std::to_string(gt_all.size()) + " (give --frames for a frame-skip result)");
    in.gt = gt_all;
    for (std::size_t i = 0; i < gt_all.size(); ++i) in.frames.push_back(i);
    return in;
  }
  if (!std::is_sorted(gt.times.begin(), gt.times.end()))
    throw Error(gt_file + ": time stamps must increase");
  if (by_time) in.frames = associate_by_time(gt.times, gt_file, result.times, result_file, max_stamp_gap_s);
  else in.frames = read_frame_indices(frames_file);
  if (in.frames.size() != in.result.size())
    throw Error(frames_file + ": " + std::to_string(in.frames.size()) + " frame indices for " +
                std::to_string(in.result.size()) + " poses in " + result_file);
  for (std::size_t k = 0; k < in.frames.size(); ++k) {
    if (in.frames[k] >= gt_all.size())
      throw Error(frames_file + ": frame " + std::to_string(in.frames[k]) + " beyond the " +
                  std::to_string(gt_all.size()) + " poses of " + gt_file);
    in.gt.push_back(gt_all[in.frames[k]]);
  }
  if (in.frames.size() >= 2) {
    in.delta = int(in.frames[1] - in.frames[0]);
    for (std::size_t k = 2; k < in.frames.size(); ++k)
      if (int(in.frames[k] - in.frames[k - 1]) != in.delta)
        throw Error((by_time ? result_file + ": ground-truth" : frames_file + ":") + " frame step changes at line " +
                    std::to_string(k + 1) + " (a frame-skip result has a constant step)");
  }
  return in;
}

Evaluation evaluate(const EvaluationInput& in, KittiMetricConfig config) {
  Evaluation e;
  config.frame_period *= in.delta;
  e.segments = sequence_errors(in.gt, in.result, config);
  for (auto& s : e.segments) s.first_frame = int(in.frames[std::size_t(s.first_frame)]);  // original frame numbers
  e.kitti = summarize(e.segments, config);
  e.ate = absolute_trajectory_error(in.gt, in.result);
  e.rpe = relative_pose_error(in.gt, in.result, 1);
  e.frames = int(in.gt.size());
  e.delta = in.delta;
  const auto dist = trajectory_distances(in.gt);
  e.path_length = dist.empty() ? 0.0 : dist.back();
  return e;
}

namespace {
nlohmann::json stats_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"max", s.max}, {"count", s.count}};
}
}  // namespace

std::string evaluation_json(const Evaluation& e) {
  nlohmann::json j;
  j["t_rel"] = e.kitti.t_rel;
  j["r_rel"] = e.kitti.r_rel;
  j["segments"] = e.kitti.segments;
  j["frames"] = e.frames;
  j["delta"] = e.delta;
  j["path_length_m"] = e.path_length;
  for (const auto& l : e.kitti.per_length)
    j["per_length"].push_back({{"length", l.length}, {"t_rel", l.t_rel}, {"r_rel", l.r_rel}, {"segments", l.segments}});
  j["ate_m"] = stats_json(e.ate.translation);
  j["rpe_translation_m"] = stats_json(e.rpe.translation);
  j["rpe_rotation_deg"] = stats_json(e.rpe.rotation);
  return j.dump(2) + "\n";
}

std::string evaluation_summary(const Evaluation& e) {
  char buf[256];
  std::string o;
  std::snprintf(buf, sizeof buf, "frames %d (delta %d), path %.1f m, segments %d\n", e.frames, e.delta, e.path_length,
                e.kitti.segments);
  o += buf;
  std::snprintf(buf, sizeof buf, "t_rel %.4f %%   r_rel %.4f deg/100m\n", e.kitti.t_rel, e.kitti.r_rel);
  o += buf;
  for (const auto& l : e.kitti.per_length)
    if (l.segments) {
      std::snprintf(buf, sizeof buf, "  %4.0f m: t_rel %.4f %%  r_rel %.4f deg/100m  (%d segments)\n", l.length, l.t_rel,
                    l.r_rel, l.segments);
      o += buf;
    }
  std::snprintf(buf, sizeof buf, "ATE rmse %.4f m (max %.4f)   RPE rmse %.4f m, %.4f deg per step\n", e.ate.translation.rmse,
                e.ate.translation.max, e.rpe.translation.rmse, e.rpe.rotation.rmse);
  o += buf;
  return o;
}

void write_segment_errors(const std::string& path, const std::vector<SegmentError>& errors) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot create file");
  char buf[160];
  for (const auto& e : errors) {
    std::snprintf(buf, sizeof buf, "%d %f %f %f %f\n", e.first_frame, e.r_err, e.t_err, e.length, e.speed);
    out << buf;
  }
}

}  // namespace sp
