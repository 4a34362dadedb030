#include "mapping/odometry_pipeline.hpp"

#include <algorithm>

#include "common/log.hpp"

namespace sp {

namespace {

MappingConfig mapping_for(const PipelineConfig& cfg, std::size_t frame_skip) {
  MappingConfig m = cfg.mapping;
  if (cfg.frontend == "stickypillars") {
    m.plane_leaf = cfg.stickypillars.mapping_plane_leaf;
    const std::size_t extra = std::size_t(cfg.stickypillars.mapping_rounds_per_skip) * (frame_skip - 1);
    m.rounds = int(std::min<std::size_t>(MappingConfig::kMaxRounds, std::size_t(m.rounds) + extra));
  }
  return m;
}

}  // namespace

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, std::size_t frame_skip)
    : cfg_(cfg),
      front_end_(make_front_end(cfg.frontend, cfg.odometry, cfg.stickypillars)),
      mapping_(mapping_for(cfg, frame_skip < 1 ? 1 : frame_skip)) {
  validate(cfg.features);
}

OdometryPipeline::~OdometryPipeline() = default;

void OdometryPipeline::warn(const std::string& message) {
  ++warnings_;
  log_warn("frame " + std::to_string(frames_) + ": " + message);
}

FrameResult OdometryPipeline::process(const PointCloud& cloud) {
  FrameResult r;
  Stopwatch total, stage;
  const Features features = extract_features(cloud, cfg_.features);
  r.ms_features = stage.elapsed_ms();
  r.sharp = features.sharp.size();
  r.flat = features.flat.size();
  r.less_sharp = features.less_sharp.size();
  r.less_flat = features.less_flat.size();

  if (features.less_sharp.size() + features.less_flat.size() < std::size_t(cfg_.min_feature_points)) {
    // Degenerate scan (empty, tiny, or blinded): keep the constant-velocity prediction from the refined
    // motion, and restart the front-end's reference on the next good scan.
    r.degenerate = true;
    warn("degenerate scan (" + std::to_string(cloud.size()) + " points, " +
         std::to_string(r.less_sharp + r.less_flat) + " feature points): pose predicted");
    front_end_->reset();
    r.T_w_curr = T_w_last_ * T_last_curr_;
    r.T_wodom_curr = mapping_.T_wmap_wodom().inverse() * r.T_w_curr;
  } else {
    stage.reset();
    const FrontEndResult fe = front_end_->estimate(cloud, features);
    r.ms_front_end = stage.elapsed_ms();
    r.front_end = fe.status;
    r.fallback = fe.fallback;
    if (fe.fallback) {
      ++fallbacks_;
      log_warn("frame " + std::to_string(frames_) + ": " + front_end_->name() + " fell back (" + fe.fallback_reason + ")");
    }
    if (fe.status == FrontEndStatus::few_correspondences) warn("front-end found few correspondences");
    r.T_wodom_curr = T_wodom_last_ * fe.T_last_curr();  // the first result is the identity

    stage.reset();
    // StickyPillars: a front-end pose far from the constant-velocity prediction is checked by the map.
    const Pose T_w_predicted = T_w_last_ * T_last_curr_;
    const Pose T_w_guess = mapping_.guess(r.T_wodom_curr);
    const StickyPillarsFrontEndConfig& spc = cfg_.stickypillars;
    const bool check = cfg_.frontend == "stickypillars" && spc.second_guess && mapped_frames_ > 1 &&
                       pose_gap(T_w_guess, T_w_predicted).exceeds(spc.second_guess_gap_m, spc.second_guess_gap_deg);
    // The map decides among more guesses, widened, when the front-end's pose is uncertain (hypotheses.hpp).
    MappingGuesses guesses;
    if (mapped_frames_ > 0)
      guesses = choose_guesses(cfg_.hypotheses, {T_w_guess, T_w_last_, T_last_curr_, &fe, last_poor_fit_});
    if (check && !guesses.wide) guesses.others.push_back(T_w_predicted);
    const MappingResult m = mapping_.process(features, r.T_wodom_curr, guesses);
    r.second_guess_tried = !guesses.others.empty();
    r.second_guess_kept = m.second_guess_kept;
    r.widened = guesses.wide && m.matched;
    r.rescued = m.rescued;
    second_guesses_ += r.second_guess_tried ? 1 : 0;
    second_guesses_kept_ += m.second_guess_kept ? 1 : 0;
    widened_ += r.widened ? 1 : 0;
    rescued_ += r.rescued ? 1 : 0;
    last_poor_fit_ = m.poor_fit;
    r.ms_mapping = stage.elapsed_ms();
    timings_.map_gather.add(m.ms_gather);
    timings_.map_index.add(m.ms_index);
    timings_.map_refine.add(m.ms_refine);
    timings_.map_insert.add(m.ms_insert);
    r.T_w_curr = m.T_w_curr;
    r.mapped = m.matched;
    if (!m.matched && mapped_frames_ > 0) warn("map too small to match (" + std::to_string(m.map_edges) + " edge, " +
                                        std::to_string(m.map_planes) + " plane points)");
    r.degenerate_directions = m.degenerate_directions;
    r.observability = m.observability;
    r.fit_fraction = m.fit_fraction;
    r.poor_fit = m.poor_fit;
    if (m.degenerate_directions > 0) {
      ++geometry_degenerate_;
      warn("geometry degenerate: " + std::to_string(m.degenerate_directions) +
           " unobserved direction(s) in the scan-to-map fit");
    }
    if (m.poor_fit) {
      ++poor_fits_;
      warn("poor fit to the map: " + std::to_string(int(100 * m.fit_fraction)) + " % of the feature points matched");
    }
    ++mapped_frames_;
  }
  if (frames_ > 0) {
    T_last_curr_ = T_w_last_.inverse() * r.T_w_curr;
    front_end_->observe_refined(T_last_curr_);
  }
  r.map_points = mapping_.map().points();
  T_wodom_last_ = r.T_wodom_curr;
  T_w_last_ = r.T_w_curr;
  ++frames_;

  timings_.features.add(r.ms_features);
  timings_.front_end.add(r.ms_front_end);
  timings_.mapping.add(r.ms_mapping);
  timings_.total.add(total.elapsed_ms());
  return r;
}

}  // namespace sp
