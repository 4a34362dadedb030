#include "pipeline/odometry_pipeline.hpp"

#include <algorithm>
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
    : OdometryPipeline(cfg, make_front_end(cfg.frontend, cfg.odometry, cfg.stickypillars), frame_skip) {}

OdometryPipeline::OdometryPipeline(const PipelineConfig& cfg, std::unique_ptr<FrontEnd> front_end,
                                   std::size_t frame_skip)
    : cfg_(cfg),
      front_end_(std::move(front_end)),
      gate_(cfg.gate, cfg.hypotheses, frame_skip, fine_basin(cfg.mapping)),
      mapping_(for_step(cfg.mapping, double(std::max<std::size_t>(frame_skip, 1)))) {
  if (!front_end_) throw Error("odometry pipeline: no front-end given");
  validate(cfg.features);
  split_rings_ = needs_azimuth_split(cfg_.features, *front_end_);
}

void RunTally::add(const FrameResult& r) {
  ++frames;
  warnings += std::size_t(r.warnings);
  fallbacks += r.fallback ? 1 : 0;
  ambiguous_placed += r.placed_by_prior ? 1 : 0;
  geometry_degenerate += r.degenerate_directions > 0 ? 1 : 0;
  poor_fits += r.poor_fit ? 1 : 0;
  second_guesses += r.second_guess_tried ? 1 : 0;
  second_guesses_kept += r.second_guess_tried && r.second_guess_kept && !r.rescued ? 1 : 0;
  widened += r.widened ? 1 : 0;
  rescued += r.rescued ? 1 : 0;
  any_side += r.any_side ? 1 : 0;
  two_step += r.two_step ? 1 : 0;
  ++decisions[to_string(r.gate.decision)];
  if (r.mapped) ++kept[r.gate.kept];
}

OdometryPipeline::~OdometryPipeline() = default;

void OdometryPipeline::keep_map(double leaf) { kept_map_.emplace(leaf); }

void OdometryPipeline::warn(FrameResult& r, const std::string& message) {
  ++r.warnings;
  log_warn("frame " + std::to_string(tally_.frames) + ": " + message);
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

OdometryPipeline::ScanWork OdometryPipeline::work_on(const PointCloud& cloud, WorkShare* beside_mapping) {
  ScanWork w;
  w.id = ScanId::of(cloud);
  Stopwatch stage;
  w.points = cloud;
  correct_elevation(w.points, cfg_.elevation_correction_deg);
  // One ring split for the features and the key-points (both need the rings; their curvatures differ:
  // A-LOAM's and the paper's Eq. 1), when either reads it.
  if (split_rings_) w.rings = split_rings_by_azimuth(w.points);
  const Scan scan{w.points, w.features, split_rings_ ? &w.rings : nullptr};
  const auto extract = [&](WorkShare* share) {
    w.features = extract_features(w.points, w.rings, cfg_.features, share);
    w.degenerate = w.features.less_sharp.size() + w.features.less_flat.size() < std::size_t(cfg_.min_feature_points);
  };
  // The match, or for a degenerate scan (empty, tiny, or blinded) the front-end's reset: it restarts its
  // reference on the next good scan.
  const auto match = [&] {
    const Stopwatch sw;
    if (w.degenerate) front_end_->reset();
    else front_end_->match(scan);
    w.ms_match += sw.elapsed_ms();
  };
  if (beside_mapping != nullptr && !front_end_->reads_features()) {
    // On the worker beside the mapping, for a match that reads no features: the front-end's own work first,
    // then the features, whose rings the main thread shares once it has mapped its scan (the end of this
    // work is what it waits for); a degenerate scan's reset follows the match.
    front_end_->prepare(w.points, w.rings);
    match();
    extract(beside_mapping);
    if (w.degenerate) front_end_->reset();
    w.ms_features = stage.elapsed_ms() - w.ms_match;
    return w;
  }
  // The features first (the match reads them, or nobody waits to share them), and beside them the
  // front-end's own work; an exception of either is rethrown here, never lost inside the parallel region.
  std::exception_ptr failure[2];
#pragma omp parallel sections num_threads(2) if (cfg_.threads > 1)
  {
#pragma omp section
    {
      try {
        extract(nullptr);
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
  match();
  return w;
}

OdometryPipeline::ScanWork OdometryPipeline::take_work(const PointCloud& cloud) {
  if (!ahead_) return work_on(cloud, nullptr);
  ScanWork work = std::move(*ahead_);
  ahead_.reset();
  if (work.failure) std::rethrow_exception(work.failure);
  if (!(work.id == ScanId::of(cloud)))
    throw Error("odometry pipeline: scan " + std::to_string(tally_.frames) + " is not the `next` scan given with scan " +
                std::to_string(tally_.frames - 1) + " (" + std::to_string(cloud.size()) + " points, expected " +
                std::to_string(work.id.size) + ")");
  return work;
}

MotionGate::Decision OdometryPipeline::decide(const ScanWork& work, FrameResult& r) {
  Stopwatch stage;
  // Matched already (frame pipelining): the front-end only reports, and the gate decides.
  const FrontEndResult measured =
      front_end_->estimate(Scan{work.points, work.features, split_rings_ ? &work.rings : nullptr});
  MotionGate::Decision d = gate_.decide(*front_end_, measured);
  r.front_end = measured.status == FrontEndStatus::initialising || measured.status == FrontEndStatus::few_correspondences
                    ? measured.status
                    : FrontEndStatus::tracked;
  r.fallback = d.record.fallback();
  r.placed_by_prior = d.record.decision == GateDecision::placed_by_prior;
  if (r.fallback)
    log_warn("frame " + std::to_string(tally_.frames) + ": " + front_end_->name() + " fell back (" + d.record.why + ")");
  if (measured.status == FrontEndStatus::few_correspondences) warn(r, "front-end found few correspondences");
  r.ms_front_end = work.ms_match + stage.elapsed_ms();
  return d;
}

void OdometryPipeline::predict_degenerate(const PointCloud& cloud, FrameResult& r) {
  // Degenerate scan (empty, tiny, or blinded): the constant-velocity prediction from the refined motion;
  // the front-end restarts its reference on the next good scan.
  r.degenerate = true;
  warn(r, "degenerate scan (" + std::to_string(cloud.size()) + " points, " +
              std::to_string(r.less_sharp + r.less_flat) + " feature points): pose predicted");
  r.T_w_curr = gate_.predict(T_w_last_);
  r.T_wodom_curr = mapping_.T_wmap_wodom().inverse() * r.T_w_curr;
  gate_.observe_unmapped(T_w_last_, r.T_w_curr);
}

void OdometryPipeline::map_scan(const ScanWork& work, MotionGate::Decision& d, FrameResult& r) {
  Stopwatch stage;
  r.T_wodom_curr = T_wodom_last_ * d.T_last_curr;  // the first result is the identity
  const MappingGuesses guesses = gate_.guesses(d, mapping_.guess(r.T_wodom_curr), T_w_last_, mapped_frames_);
  const MappingResult m = mapping_.process(work.features, r.T_wodom_curr, guesses);
  gate_.observe(d, T_w_last_, m);
  r.gate = d.record;
  r.second_guess_tried = d.record.decision == GateDecision::second_guess && !guesses.wide;
  r.second_guess_kept = m.second_guess_kept;
  r.widened = guesses.wide && m.matched;
  r.rescued = m.rescued;
  r.any_side = m.any_side;
  r.two_step = m.two_step;
  r.ms_mapping = stage.elapsed_ms();
  timings_.map_gather.add(m.ms_gather);
  timings_.map_refine.add(m.ms_refine);
  timings_.map_insert.add(m.ms_insert);
  r.T_w_curr = m.T_w_curr;
  r.mapped = m.matched;
  if (!m.matched && mapped_frames_ > 0)
    warn(r, "map too small to match (" + std::to_string(m.map_edges) + " edge, " + std::to_string(m.map_planes) +
                " plane points)");
  r.degenerate_directions = m.degenerate_directions;
  r.observability = m.observability;
  r.fit_fraction = m.fit_fraction;
  r.poor_fit = m.poor_fit;
  if (m.degenerate_directions > 0)
    warn(r, "geometry degenerate: " + std::to_string(m.degenerate_directions) +
                " unobserved direction(s) in the scan-to-map fit");
  if (m.poor_fit)
    warn(r, "poor fit to the map: " + std::to_string(int(100 * m.fit_fraction)) + " % of the feature points matched");
  ++mapped_frames_;
  if (kept_map_) {
    kept_map_->insert(work.features.less_sharp, r.T_w_curr);
    kept_map_->insert(work.features.less_flat, r.T_w_curr);
  }
}

FrameResult OdometryPipeline::process(const PointCloud& cloud, const PointCloud* next) {
  FrameResult r;
  Stopwatch total;
  ScanWork work = take_work(cloud);
  r.ms_features = work.ms_features;
  r.sharp = work.features.sharp.size();
  r.flat = work.features.flat.size();
  r.less_sharp = work.features.less_sharp.size();
  r.less_flat = work.features.less_flat.size();
  MotionGate::Decision decision;
  if (!work.degenerate) decision = decide(work, r);
  // The next scan's own work beside this one's mapping; the front-end has been read for this scan, so the
  // next one's match may replace its state. Should the mapping throw, the guard waits for the work before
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
    share_.begin();
    next_done = worker_->submit([this, next, &next_work] {
      struct End {
        WorkShare& share;
        ~End() { share.end(); }
      } end{share_};
      try {
        next_work = work_on(*next, &share_);
      } catch (...) {
        ScanWork failed;
        failed.failure = std::current_exception();
        next_work = std::move(failed);
      }
    });
  }
  if (work.degenerate) predict_degenerate(cloud, r);
  else map_scan(work, decision, r);
  r.map_points = mapping_.map().points();
  T_wodom_last_ = r.T_wodom_curr;
  T_w_last_ = r.T_w_curr;
  tally_.add(r);
  timings_.features.add(r.ms_features);
  timings_.front_end.add(r.ms_front_end);
  timings_.mapping.add(r.ms_mapping);
  if (next_done.valid()) {
    share_.help();  // the next scan's rings, until its work ends
    next_done.get();
    ahead_ = std::move(next_work);
  }
  timings_.total.add(total.elapsed_ms());
  return r;
}

}  // namespace sp
