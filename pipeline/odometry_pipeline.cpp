#include "pipeline/odometry_pipeline.hpp"

#include <exception>
#include <future>
#include <string>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/worker.hpp"
#include "data/elevation_correction.hpp"

namespace sp {

bool needs_azimuth_split(const FeatureConfig& features, const FrontEnd& front_end) {
  return features.ring_method == "azimuth" || front_end.reads_rings();
}

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, std::size_t frame_skip)
    : OdometryPipeline(cfg, make_front_end(cfg, frame_skip)) {}

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, FrontEndSetup setup)
    : cfg_(cfg),
      front_end_(std::move(setup.front_end)),
      gating_(setup.gating),
      mapping_(setup.mapping),
      motion_(cfg.prior_known_after) {
  validate(cfg.features);
  split_rings_ = needs_azimuth_split(cfg_.features, *front_end_);
}

OdometryPipeline::~OdometryPipeline() = default;

void OdometryPipeline::keep_map(double leaf) { kept_map_.emplace(leaf); }

void OdometryPipeline::warn(const std::string& message) {
  ++warnings_;
  log_warn("frame " + std::to_string(frames_) + ": " + message);
}

OdometryPipeline::ScanId OdometryPipeline::ScanId::of(const PointCloud& cloud) {
  ScanId id;
  id.size = cloud.size();
  if (!cloud.empty()) id.first = cloud.front(), id.last = cloud.back();
  return id;
}

bool OdometryPipeline::ScanId::operator==(const ScanId& o) const {
  return size == o.size && first.xyz() == o.first.xyz() && last.xyz() == o.last.xyz();
}

OdometryPipeline::ScanWork OdometryPipeline::work_on(const PointCloud& cloud) {
  ScanWork w;
  w.id = ScanId::of(cloud);
  Stopwatch stage;
  w.points = cloud;
  correct_elevation(w.points, cfg_.elevation_correction_deg);
  // One ring split for the features and the key-points (both need the rings; their curvatures differ:
  // A-LOAM's and the paper's Eq. 1), when either reads it.
  if (split_rings_) w.rings = split_rings_by_azimuth(w.points);
  // Two independent parts of the scan's work side by side; an exception of either is rethrown here, never
  // lost inside the parallel region.
  std::exception_ptr failure[2];
#pragma omp parallel sections num_threads(2) if (cfg_.threads > 1)
  {
#pragma omp section
    {
      try {
        w.features = extract_features(w.points, w.rings, cfg_.features);
      } catch (...) {
        failure[0] = std::current_exception();
      }
    }
#pragma omp section
    {
      try {
        front_end_->prepare(w.points, w.rings);
      } catch (...) {
        failure[1] = std::current_exception();
      }
    }
  }
  for (const std::exception_ptr& e : failure)
    if (e) std::rethrow_exception(e);
  w.ms_features = stage.elapsed_ms();
  stage.reset();
  // Degenerate scan (empty, tiny, or blinded): the front-end restarts its reference on the next good scan.
  w.degenerate = w.features.less_sharp.size() + w.features.less_flat.size() < std::size_t(cfg_.min_feature_points);
  if (w.degenerate) front_end_->reset();
  else front_end_->match(Scan{w.points, w.features, split_rings_ ? &w.rings : nullptr});
  w.ms_match = stage.elapsed_ms();
  return w;
}

FrameResult OdometryPipeline::process(const PointCloud& cloud, const PointCloud* next) {
  FrameResult r;
  Stopwatch total, stage;
  ScanWork work;
  if (ahead_) {
    work = std::move(*ahead_);
    ahead_.reset();
    if (work.failure) std::rethrow_exception(work.failure);
    if (!(work.id == ScanId::of(cloud)))
      throw Error("odometry pipeline: scan " + std::to_string(frames_) + " is not the `next` scan given with scan " +
                  std::to_string(frames_ - 1) + " (" + std::to_string(cloud.size()) + " points, expected " +
                  std::to_string(work.id.size) + ")");
  } else {
    work = work_on(cloud);
  }
  const Features& features = work.features;
  r.ms_features = work.ms_features;
  r.sharp = features.sharp.size();
  r.flat = features.flat.size();
  r.less_sharp = features.less_sharp.size();
  r.less_flat = features.less_flat.size();

  FrontEndResult fe;
  // A trusted prediction stood in for a front-end pose that disagreed with it, or for one the front-end
  // refused as ambiguous: the prediction stays trusted.
  bool held_to_prediction = false;
  if (!work.degenerate) {
    stage.reset();
    const MotionPrior prior = motion_.prior();
    // Matched already (frame pipelining): the front-end only decides with the prior.
    fe = front_end_->estimate(Scan{work.points, features, split_rings_ ? &work.rings : nullptr}, prior);
    if (prior.known && motion_trusted_) {
      const bool refused = fe.fallback;
      // Refused for disagreeing with the prediction: the front-end's own gate offers its motion as an alternative.
      const bool disagreed = refused && !fe.alternatives.empty();
      fe = gate_kinematics(gating_, fe, prior.T_last_curr, last_poor_fit_);
      held_to_prediction = disagreed || fe.ambiguous || (fe.fallback && !refused);
    }
    r.ms_front_end = work.ms_match + stage.elapsed_ms();
  }
  // The next scan's own work beside this one's mapping; the front-end has decided on this scan, so the next
  // one's match may replace its state. Should the mapping throw, the guard waits for the work before
  // `next_work` goes out of scope.
  std::optional<ScanWork> next_work;
  std::future<void> next_done;
  struct WaitFor {
    std::future<void>& done;
    ~WaitFor() {
      if (done.valid()) done.wait();
    }
  } wait_for_next{next_done};
  if (next != nullptr && cfg_.threads > 1) {
    if (!worker_) worker_ = std::make_unique<Worker>();
    next_done = worker_->submit([this, next, &next_work] {
      try {
        next_work = work_on(*next);
      } catch (...) {
        ScanWork failed;
        failed.failure = std::current_exception();
        next_work = std::move(failed);
      }
    });
  }

  if (work.degenerate) {
    // Degenerate scan (empty, tiny, or blinded): keep the constant-velocity prediction from the refined
    // motion, and restart the front-end's reference on the next good scan.
    r.degenerate = true;
    motion_trusted_ = false;
    warn("degenerate scan (" + std::to_string(cloud.size()) + " points, " +
         std::to_string(r.less_sharp + r.less_flat) + " feature points): pose predicted");
    r.T_w_curr = motion_.predict(T_w_last_);
    r.T_wodom_curr = mapping_.T_wmap_wodom().inverse() * r.T_w_curr;
  } else {
    r.front_end = fe.status;
    r.fallback = fe.fallback;
    r.placed_by_prior = fe.placed_by_prior;
    ambiguous_placed_ += fe.placed_by_prior ? 1 : 0;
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
    // The second guess proper: the prediction beside an unwidened front-end pose (a widened frame's other
    // guesses, and a rescue's, are counted as widened and rescued).
    r.second_guess_tried = !guesses.wide && !guesses.others.empty();
    r.second_guess_kept = m.second_guess_kept;
    r.widened = guesses.wide && m.matched;
    r.rescued = m.rescued;
    second_guesses_ += r.second_guess_tried ? 1 : 0;
    second_guesses_kept_ += r.second_guess_tried && m.second_guess_kept && !m.rescued ? 1 : 0;
    widened_ += r.widened ? 1 : 0;
    rescued_ += r.rescued ? 1 : 0;
    last_poor_fit_ = m.poor_fit;
    motion_trusted_ = (!fe.fallback || held_to_prediction) && !m.poor_fit;
    r.ms_mapping = stage.elapsed_ms();
    timings_.map_gather.add(m.ms_gather);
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
    if (kept_map_) {
      kept_map_->insert(features.less_sharp, r.T_w_curr);
      kept_map_->insert(features.less_flat, r.T_w_curr);
    }
  }
  if (frames_ > 0) motion_.observe(T_w_last_, r.T_w_curr);
  r.map_points = mapping_.map().points();
  T_wodom_last_ = r.T_wodom_curr;
  T_w_last_ = r.T_w_curr;
  ++frames_;

  timings_.features.add(r.ms_features);
  timings_.front_end.add(r.ms_front_end);
  timings_.mapping.add(r.ms_mapping);
  if (next_done.valid()) {
    next_done.get();
    ahead_ = std::move(next_work);
  }
  timings_.total.add(total.elapsed_ms());
  return r;
}

}  // namespace sp
