#include "pipeline/gating.hpp"

#include <algorithm>
#include <string>

namespace sp {

namespace {

// Appends T unless it is within the duplicate gap of guess 0 or of one already listed.
void add_distinct(const HypothesisConfig& cfg, const Pose& first, std::vector<Pose>& list, const Pose& T) {
  if (!pose_gap(first, T).exceeds(cfg.duplicate_gap_m, cfg.duplicate_gap_deg)) return;
  for (const Pose& other : list)
    if (!pose_gap(other, T).exceeds(cfg.duplicate_gap_m, cfg.duplicate_gap_deg)) return;
  list.push_back(T);
}

// The time of one processed step (s): the sequence's frame period times the frame skip (at least 1).
double step_time_s(const HypothesisConfig& cfg, std::size_t frame_skip) {
  return cfg.frame_period_s * double(std::max<std::size_t>(frame_skip, 1));
}

// A car moving a whole step of `step_m` cannot stand still one step later, at `max_deceleration`.
bool can_stop(const HypothesisConfig& cfg, std::size_t frame_skip, double step_m) {
  const double dt = step_time_s(cfg, frame_skip);
  return step_m <= cfg.max_deceleration * dt * dt;
}

MappingGuesses hypotheses(const HypothesisConfig& cfg, std::size_t frame_skip, const GuessInputs& in,
                          const Pose& T_w_predicted) {
  MappingGuesses g;
  if (!cfg.enabled) return g;
  // Guesses that the basin's coarse rounds bring together are duplicates from there on.
  g.merge_gap_m = cfg.duplicate_gap_m, g.merge_gap_deg = cfg.duplicate_gap_deg;
  std::vector<Pose> all;
  add_distinct(cfg, in.T_w_guess, all, T_w_predicted);
  if (in.front_end != nullptr)
    for (const Pose& refused : in.front_end->alternatives) add_distinct(cfg, in.T_w_guess, all, in.T_w_last * refused);
  if (cfg.constant_translation) {
    Pose straight = Pose::Identity();
    straight.translation() = in.T_last_curr.translation();
    add_distinct(cfg, in.T_w_guess, all, in.T_w_last * straight);
  }
  if (cfg.zero_motion && can_stop(cfg, frame_skip, in.T_last_curr.translation().norm()))
    add_distinct(cfg, in.T_w_guess, all, in.T_w_last);
  const double dt = std::min(step_time_s(cfg, frame_skip), cfg.uncertain_growth_until_s);
  const double gap_m = std::max(cfg.uncertain_gap_m, cfg.uncertain_acceleration * dt * dt);
  const double gap_deg = std::max(cfg.uncertain_gap_deg, cfg.uncertain_angular_acceleration * dt * dt);
  // With one scan mapped no motion has been measured yet: the "prediction" is the identity, and a front-end
  // pose far from it says nothing against the pose. Counting that gap widened the highway 29's first step
  // (1.3 m, the matcher right within 0.02 m) to the zero motion, which the map preferred (guard rails and
  // vehicles alongside sit still in the sensor frame): 0.71 m off. Zero motion stays a rescue.
  const bool uncertain = (in.front_end != nullptr && (in.front_end->fallback || !in.front_end->alternatives.empty())) ||
                         in.last_poor_fit ||
                         (in.motion_measured() && pose_gap(in.T_w_guess, T_w_predicted).exceeds(gap_m, gap_deg));
  if (uncertain) {
    g.others = std::move(all);
    g.wide = true;
  } else {
    g.rescue = std::move(all);
  }
  return g;
}

}  // namespace

double max_step_change(const GatingPolicy& policy) {
  const double dt = step_time_s(policy.hypotheses, policy.frame_skip);
  return std::max(policy.kinematics.min_change_m, policy.kinematics.max_acceleration * dt * dt);
}

FrontEndResult gate_kinematics(const GatingPolicy& policy, const FrontEndResult& fe, const Pose& T_last_curr,
                               bool last_poor_fit) {
  if (!policy.kinematics.enabled || fe.status != FrontEndStatus::tracked) return fe;
  const double bound = max_step_change(policy);
  auto change = [&](const Pose& T) { return (T.translation() - T_last_curr.translation()).norm(); };
  FrontEndResult out = fe;
  const double own_change = change(fe.T_last_curr());
  if (!fe.fallback && own_change > bound) {
    out = FrontEndResult::from_motion(T_last_curr);
    out.status = FrontEndStatus::tracked;
    out.fallback = true;
    out.fallback_reason = "motion changes by " + std::to_string(own_change) + " m in one step (at most " +
                          std::to_string(bound) + " m)";
    out.matches = fe.matches, out.inliers = fe.inliers;
    out.alternatives = fe.alternatives;
    out.alternatives.push_back(fe.T_last_curr());
  }
  if (!last_poor_fit)
    out.alternatives.erase(std::remove_if(out.alternatives.begin(), out.alternatives.end(),
                                          [&](const Pose& T) { return change(T) > bound; }),
                           out.alternatives.end());
  return out;
}

MappingGuesses choose_guesses(const GatingPolicy& policy, const GuessInputs& in) {
  if (in.mapped_frames == 0) return {};  // the first scan starts the map
  const Pose T_w_predicted = in.T_w_last * in.T_last_curr;
  MappingGuesses g = hypotheses(policy.hypotheses, policy.frame_skip, in, T_w_predicted);
  const SecondGuessPolicy& second = policy.second_guess;
  if (second.enabled && in.motion_measured() && !g.wide &&
      pose_gap(in.T_w_guess, T_w_predicted).exceeds(second.gap_m, second.gap_deg))
    g.others.push_back(T_w_predicted);
  return g;
}

}  // namespace sp
