#include "evaluation/registration/pseudo_ground_truth.hpp"

#include "common/error.hpp"

namespace sp {

PseudoGroundTruth pseudo_ground_truth(std::size_t frames, const std::function<PointCloud(std::size_t)>& load,
                                      const PseudoGroundTruthConfig& cfg, const std::function<void(std::size_t)>& progress,
                                      const std::vector<Pose>* chain) {
  const auto scan = [&](std::size_t i) {
    PointCloud c = load(i);
    correct_elevation(c, cfg.elevation_correction_deg);
    return c;
  };
  if (frames == 0) throw Error("pseudo ground truth of an empty sequence");
  if (chain != nullptr && chain->size() != frames)
    throw Error("pseudo ground truth: the chain has " + std::to_string(chain->size()) + " poses for " +
                std::to_string(frames) + " frames");
  PseudoGroundTruth out;
  out.poses.assign(frames, Pose::Identity());
  out.chained.assign(frames, Pose::Identity());
  std::vector<Pose> step(frames, Pose::Identity());  // step[i]: T_{i-1, i}
  if (chain != nullptr) {
    for (std::size_t i = 1; i < frames; ++i) step[i] = (*chain)[i - 1].inverse() * (*chain)[i];
  } else {
    PointCloud prev = scan(0);
    for (std::size_t i = 1; i < frames; ++i) {
      PointCloud cur = scan(i);
      // Constant velocity: the last step is the guess of this one (identity from rest).
      const Pose guess = i >= 2 ? step[i - 1] : Pose::Identity();
      const RegistrationOutput r = pcl_align(cfg.method, cfg.chain, prev, cur, guess);
      if (!r.ok)
        throw Error("pseudo ground truth: " + cfg.method + " gave no pose for frames " + std::to_string(i - 1) + "-" +
                    std::to_string(i) + " (too few points?)");
      step[i] = r.T_source_target;
      prev = std::move(cur);
      if (progress) progress(i);
    }
  }
  for (std::size_t i = 1; i < frames; ++i) out.chained[i] = out.chained[i - 1] * step[i];
  out.poses = out.chained;
  if (!cfg.refine_pairs) return out;
  PointCloud prev = scan(0);  // loaded again rather than kept: a real drive of 1000 scans is 2 GB
  for (std::size_t i = 1; i < frames; ++i) {
    PointCloud cur = scan(i);
    const RegistrationOutput r = pcl_align(cfg.method, cfg.refine, prev, cur, step[i]);
    prev = std::move(cur);
    if (r.ok && (r.T_source_target.translation() - step[i].translation()).norm() <= cfg.max_refine_change) {
      step[i] = r.T_source_target;
      ++out.refined;
    } else {
      ++out.kept_chained;
    }
    out.poses[i] = out.poses[i - 1] * step[i];
    if (progress) progress(frames - 1 + i);
  }
  return out;
}

}  // namespace sp
