#include "pipeline/motion_gate.hpp"

#include <algorithm>
#include <cmath>

namespace sp {

const char* to_string(GateDecision decision) {
  switch (decision) {
    case GateDecision::none: return "none";
    case GateDecision::initialising: return "initialising";
    case GateDecision::predicted: return "predicted";
    case GateDecision::accepted: return "accepted";
    case GateDecision::second_guess: return "second_guess";
    case GateDecision::uncertain: return "uncertain";
    case GateDecision::placed_by_prior: return "placed_by_prior";
    case GateDecision::held: return "held";
    case GateDecision::refused: return "refused";
  }
  return "?";
}

MotionGate::MotionGate(const MotionGateConfig& cfg, const HypothesisConfig& hypotheses, std::size_t frame_skip,
                       const PoseGap& basin)
    : cfg_(cfg),
      hypotheses_(hypotheses),
      step_time_s_(cfg.frame_period_s * double(std::max<std::size_t>(frame_skip, 1))),
      basin_(basin) {}

PoseGap MotionGate::deviation_bound() const {
  const double n = double(std::max<std::size_t>(deviations_, 1));
  const double k = cfg_.deviation_sigmas;
  // The floor wins over the cap: the noise is what a measurement cannot do better than.
  return {std::max(k * cfg_.noise_m, std::min(k * std::sqrt(deviation_sq_m_ / n), basin_.metres)),
          std::max(k * cfg_.noise_deg, std::min(k * std::sqrt(deviation_sq_deg_ / n), basin_.degrees))};
}

double MotionGate::kinematic_bound_m() const {
  return std::max(deviation_bound().metres, cfg_.max_acceleration * step_time_s_ * step_time_s_);
}

void MotionGate::refit_near_prediction(FrontEnd& front_end, Decision& d) const {
  // A front-end that starts from its own last estimate (A-LOAM) stays in a wrong basin once it has left the
  // right one; its step again from the prediction is one more hypothesis for the map.
  if (!cfg_.enabled) return;
  const FrontEndResult near = front_end.refit_near(T_pred_);
  if (sp::measured(near.status)) d.refit = near.T_last_curr();
}

MotionGate::Decision MotionGate::decide(FrontEnd& front_end, const FrontEndResult& measured) const {
  Decision d;
  GateRecord& rec = d.record;
  rec.measured = measured.status;
  rec.bound = deviation_bound();
  rec.kinematic_bound_m = kinematic_bound_m();
  rec.trusted = cfg_.enabled && trusted_;
  d.alternatives = measured.alternatives;
  const auto stand_in = [&](GateDecision decision, const std::string& why) {
    d.T_last_curr = T_pred_;
    rec.decision = decision;
    rec.why = why;
    return d;
  };
  switch (measured.status) {
    case FrontEndStatus::initialising: return stand_in(GateDecision::initialising, "");
    case FrontEndStatus::predicted: return stand_in(GateDecision::predicted, "");
    case FrontEndStatus::refused: return stand_in(GateDecision::refused, measured.reason);
    case FrontEndStatus::ambiguous: {
      // The prediction picks the branch, the scans place it; within the bound it is as good as a measured
      // motion, else the trusted prediction stands in, still trusted (the scans did not contradict it).
      if (!rec.trusted) return stand_in(GateDecision::refused, measured.reason);
      const FrontEndResult near = front_end.refit_near(T_pred_);
      const PoseGap gap = pose_gap(T_pred_, near.T_last_curr());
      if (!sp::measured(near.status) || gap.exceeds(rec.bound.metres, rec.bound.degrees))
        return stand_in(GateDecision::held, measured.reason + ", not placed near the prediction");
      d.T_last_curr = near.T_last_curr();
      rec.deviation = gap;
      rec.decision = GateDecision::placed_by_prior;
      return d;
    }
    case FrontEndStatus::tracked:
    case FrontEndStatus::few_correspondences: break;
  }
  d.T_last_curr = measured.T_last_curr();
  if (predicts()) rec.deviation = pose_gap(T_pred_, d.T_last_curr);
  const PoseGap noise{rec.bound.metres / cfg_.deviation_sigmas, rec.bound.degrees / cfg_.deviation_sigmas};
  if (rec.trusted && rec.deviation.metres > rec.kinematic_bound_m) {
    // Guard rails that run with the car make a matcher's motion come out near zero on a highway: metres
    // off a trusted prediction within one step, which no car can do.
    d.alternatives.push_back(d.T_last_curr);
    refit_near_prediction(front_end, d);
    return stand_in(GateDecision::held, "motion changes by " + std::to_string(rec.deviation.metres) +
                                            " m in one step (at most " + std::to_string(rec.kinematic_bound_m) + " m)");
  }
  if (rec.deviation.exceeds(rec.bound.metres, rec.bound.degrees)) {
    rec.decision = GateDecision::uncertain;
    refit_near_prediction(front_end, d);
  } else if (cfg_.enabled && rec.deviation.exceeds(noise.metres, noise.degrees)) {
    rec.decision = GateDecision::second_guess;
    refit_near_prediction(front_end, d);
  } else {
    rec.decision = GateDecision::accepted;
  }
  return d;
}

namespace {

// Appends T (named) unless it is within the duplicate gap of guess 0 or of one already listed.
void add_distinct(const HypothesisConfig& cfg, const Pose& first, std::vector<Pose>& list,
                  std::vector<std::string>& names, const Pose& T, const char* name) {
  if (!pose_gap(first, T).exceeds(cfg.duplicate_gap_m, cfg.duplicate_gap_deg)) return;
  for (const Pose& other : list)
    if (!pose_gap(other, T).exceeds(cfg.duplicate_gap_m, cfg.duplicate_gap_deg)) return;
  list.push_back(T);
  names.push_back(name);
}

bool stood_in(GateDecision decision) {
  return decision == GateDecision::initialising || decision == GateDecision::predicted ||
         decision == GateDecision::held || decision == GateDecision::refused;
}

}  // namespace

std::vector<Pose> MotionGate::first_motion_arcs() const {
  // Arcs of length s (two fine basins apart, up to first_motion_speed x dt) turning by theta (two fine
  // basins of rotation apart, each covering its half-spacing either side): |theta| at most the yaw rate x dt
  // and the lateral acceleration's bound, (s / dt) (theta / dt) <= max_acceleration, so that a fast guess
  // does not turn like a slow one. Every such motion lies within the fine basin of one arc in translation
  // and in yaw; the arc's chord is its translation.
  std::vector<Pose> arcs;
  const double spacing = 2 * basin_.metres;
  const double yaw_spacing = 2 * basin_.degrees * M_PI / 180.0;
  if (hypotheses_.first_motion_speed <= 0 || !std::isfinite(spacing) || !(spacing > 0) || !std::isfinite(yaw_spacing))
    return arcs;
  const double dt = step_time_s_;
  const int n = int(std::ceil(hypotheses_.first_motion_speed * dt / spacing));
  const double max_yaw = hypotheses_.first_motion_yaw_rate_deg * M_PI / 180.0 * dt;
  for (int k = 1; k <= n; ++k) {
    const double s = k * spacing;
    const double theta_max = std::min(max_yaw, cfg_.max_acceleration * dt * dt / s);
    // The last turn whose half-spacing still reaches theta_max.
    const int m = yaw_spacing > 0 ? int(std::floor(theta_max / yaw_spacing + 0.5)) : 0;
    for (int j = 0; j <= 2 * m; ++j) {
      const int turn = (j + 1) / 2 * (j % 2 == 1 ? 1 : -1);  // 0, +1, -1, +2, -2, ...
      const double theta = turn * yaw_spacing;
      const double chord = theta == 0 ? s : s * std::sin(theta / 2) / (theta / 2);
      Pose arc = Pose::Identity();
      arc.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      // The sensor's x is the heading.
      arc.translation() = chord * Eigen::Vector3d(std::cos(theta / 2), std::sin(theta / 2), 0);
      arcs.push_back(arc);
    }
  }
  return arcs;
}

MappingGuesses MotionGate::guesses(Decision& d, const Pose& T_w_guess, const Pose& T_w_last,
                                   std::size_t mapped_frames) const {
  d.guess_names = {stood_in(d.record.decision) ? "prediction" : "front-end"};
  MappingGuesses g;
  if (mapped_frames == 0) return g;  // the first scan starts the map
  GateRecord& rec = d.record;
  const Pose T_w_predicted = predict(T_w_last);
  // The first motion has no refined motion to check it against: the map refines it with the wider basin, from
  // the front-end's and from guesses on the arcs a car can drive (first_motion_arcs), not from the hypotheses
  // (they predict nothing yet, and zero motion, which lays the scan onto the first, is what guard rails that
  // run with the car favour). A local step saw the motion only within its basin of the identity, a matcher's
  // pair may be aliased; the map, of one scan, ranks the guesses on their common points.
  const bool first_motion = !predicts();
  if (hypotheses_.enabled) g.merge_gap_m = hypotheses_.duplicate_gap_m, g.merge_gap_deg = hypotheses_.duplicate_gap_deg;
  rec.wide = hypotheses_.enabled &&
             (first_motion || rec.fallback() || rec.decision == GateDecision::uncertain || last_poor_fit_);
  if (first_motion) {
    g.wide = rec.wide;
    g.on_common_points = true;  // the map holds one scan
    if (cfg_.enabled && rec.wide)
      for (const Pose& T : first_motion_arcs()) {
        g.others.push_back(T_w_last * T);
        d.guess_names.push_back("forward");
      }
    return g;
  }
  if (!rec.wide && rec.decision == GateDecision::second_guess) {
    g.others.push_back(T_w_predicted);
    d.guess_names.push_back("prediction");
    const PoseGap duplicate{hypotheses_.duplicate_gap_m, hypotheses_.duplicate_gap_deg};
    if (d.refit && pose_gap(T_w_last * *d.refit, T_w_guess).exceeds(duplicate.metres, duplicate.degrees)) {
      g.others.push_back(T_w_last * *d.refit);
      d.guess_names.push_back("refit");
    }
  }
  if (!hypotheses_.enabled) return g;
  std::vector<Pose> all;
  std::vector<std::string> names;
  add_distinct(hypotheses_, T_w_guess, all, names, T_w_predicted, "prediction");
  if (d.refit) add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * *d.refit, "refit");
  // A refused motion beyond the kinematic bound is offered only after a poor fit, where the last motion
  // itself may be wrong.
  const double bound = rec.kinematic_bound_m;
  for (const Pose& T : d.alternatives)
    if (!rec.trusted || last_poor_fit_ || (T.translation() - T_pred_.translation()).norm() <= bound)
      add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * T, "alternative");
  if (hypotheses_.constant_translation) {
    Pose straight = Pose::Identity();
    straight.translation() = T_pred_.translation();
    add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * straight, "straight");
  }
  // Where the front-end measured nothing, the stand-in is the prediction; a car also changes its speed
  // and ends its turns, by metres over a step of a second or more, beyond the map's basin: the last length
  // (constant velocity) and the length changed as over the last two motions (constant acceleration),
  // whichever the prediction is not, each turning as the last motion did and straight along the heading
  // (the sensor's x).
  if (hypotheses_.constant_acceleration && rec.fallback() && motions_ >= 2) {
    const double last = T_last_curr_.translation().norm();
    const double length = accelerated_length();
    if (const std::optional<Pose> accelerating = accelerated())
      add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * *accelerating, "accelerating");
    add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * T_last_curr_, "steady");
    for (const double s : {last, length}) {
      if (!(s > 0)) continue;
      Pose ahead = Pose::Identity();
      ahead.translation() = s * Eigen::Vector3d::UnitX();
      add_distinct(hypotheses_, T_w_guess, all, names, T_w_last * ahead, "ahead");
    }
  }
  // In a corridor the map cannot tell an along-track shift, and zero motion, which lays the scan onto the
  // last one mapped, would win there: offered only when a car could have stopped within the step (speed v
  // at most max_acceleration x dt) and would have stopped within the fine basin of where it was (braking
  // distance v^2 / (2 max_acceleration)); a faster car that brakes still moves on, beyond that basin.
  const double stop_m = cfg_.max_acceleration * step_time_s_ * step_time_s_;
  const double v = T_last_curr_.translation().norm() / step_time_s_;
  const double braking_m = v * v / (2 * cfg_.max_acceleration);
  if (hypotheses_.zero_motion && T_last_curr_.translation().norm() <= stop_m && !(braking_m > basin_.metres))
    add_distinct(hypotheses_, T_w_guess, all, names, T_w_last, "zero");
  (rec.wide ? g.others : g.rescue) = std::move(all);
  g.wide = rec.wide;
  g.on_common_points = rec.wide && hypotheses_.rank_on_common_points;
  d.guess_names.insert(d.guess_names.end(), names.begin(), names.end());
  return g;
}

void MotionGate::learn(const PoseGap& deviation) {
  deviation_sq_m_ += deviation.metres * deviation.metres;
  deviation_sq_deg_ += deviation.degrees * deviation.degrees;
  ++deviations_;
}

void MotionGate::observe(Decision& d, const Pose& T_w_last, const MappingResult& m) {
  GateRecord& rec = d.record;
  rec.rescued = m.rescued;
  rec.guesses = int(d.guess_names.size());
  if (m.matched && std::size_t(m.hypothesis) < d.guess_names.size()) rec.kept = d.guess_names[std::size_t(m.hypothesis)];
  if (frames_ > 0) {
    // A motion is trusted once it was checked against a prediction of a refined motion (the first motion
    // is the front-end's alone), the front-end did not refuse, and the scan fit the map.
    const bool checked = predicts() && rec.decision != GateDecision::initialising;
    const Pose motion = T_w_last.inverse() * m.T_w_curr;
    // Learnt from trusted predictions only: a wrong one (after a wrong first step) is no deviation of a car.
    if (checked && trusted_ && m.matched && !m.poor_fit) learn(pose_gap(T_pred_, motion));
    trusted_ = checked && rec.decision != GateDecision::refused && !m.poor_fit;
    T_before_last_ = T_last_curr_;
    T_last_curr_ = motion;
    ++motions_;
    update_prediction();
  }
  last_poor_fit_ = m.poor_fit;
  ++frames_;
}

void MotionGate::observe_unmapped(const Pose& T_w_last, const Pose& T_w_curr) {
  // The scan after an unmapped one may be anywhere (a scan after a featureless one): nothing is trusted.
  trusted_ = false;
  if (frames_ > 0) {
    T_before_last_ = T_last_curr_;
    T_last_curr_ = T_w_last.inverse() * T_w_curr;
    ++motions_;
    update_prediction();
  }
  ++frames_;
}

double MotionGate::accelerated_length() const {
  return 2 * T_last_curr_.translation().norm() - T_before_last_.translation().norm();
}

std::optional<Pose> MotionGate::accelerated() const {
  if (motions_ < 2) return std::nullopt;
  const double last = T_last_curr_.translation().norm();
  const double length = accelerated_length();
  if (!(last > 0) || !(length > 0)) return std::nullopt;
  Pose T = T_last_curr_;
  T.translation() *= length / last;
  return T;
}

void MotionGate::update_prediction() {
  T_pred_ = T_last_curr_;
  if (!cfg_.predict_acceleration) return;
  const std::optional<Pose> T = accelerated();
  if (T && (T->translation() - T_last_curr_.translation()).norm() > deviation_bound().metres) T_pred_ = *T;
}

}  // namespace sp
