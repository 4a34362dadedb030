#include "pipeline/odometry_pipeline.hpp"

#include <exception>

#include "common/log.hpp"

namespace sp {

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, std::size_t frame_skip)
    : OdometryPipeline(cfg, make_front_end(cfg, frame_skip)) {}

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, FrontEndSetup setup)
    : cfg_(cfg), front_end_(std::move(setup.front_end)), gating_(setup.gating), mapping_(setup.mapping) {
  validate(cfg.features);
}

OdometryPipeline::~OdometryPipeline() = default;

void OdometryPipeline::warn(const std::string& message) {
  ++warnings_;
  log_warn("frame " + std::to_string(frames_) + ": " + message);
}

Features OdometryPipeline::extract_and_prepare(const PointCloud& cloud) {
  // Two independent parts of the scan's work side by side; an exception of either is rethrown here, never
  // lost inside the parallel region.
  Features features;
  std::exception_ptr failure[2];
#pragma omp parallel sections num_threads(2) if (cfg_.threads > 1)
  {
#pragma omp section
    {
      try {
        features = extract_features(cloud, cfg_.features);
      } catch (...) {
        failure[0] = std::current_exception();
      }
    }
#pragma omp section
    {
      try {
        front_end_->prepare(cloud);
      } catch (...) {
        failure[1] = std::current_exception();
      }
    }
  }
  for (const std::exception_ptr& e : failure)
    if (e) std::rethrow_exception(e);
  return features;
}

FrameResult OdometryPipeline::process(const PointCloud& cloud) {
  FrameResult r;
  Stopwatch total, stage;
  const Features features = extract_and_prepare(cloud);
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
    r.T_w_curr = motion_.predict(T_w_last_);
    r.T_wodom_curr = mapping_.T_wmap_wodom().inverse() * r.T_w_curr;
  } else {
    stage.reset();
    const FrontEndResult fe = front_end_->estimate(Scan{cloud, features}, motion_.prior());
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
    // The map decides among the gating policy's guesses (pipeline/gating.hpp).
    const MappingGuesses guesses = choose_guesses(
        gating_, {mapping_.guess(r.T_wodom_curr), T_w_last_, motion_.T_last_curr(), &fe, last_poor_fit_, mapped_frames_});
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
  if (frames_ > 0) motion_.observe(T_w_last_, r.T_w_curr);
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
