#include "pipeline/run_writer.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "common/error.hpp"

namespace sp {

namespace {

// The output directory, created (before any member opens a file in it).
std::filesystem::path created(const std::string& dir) {
  std::filesystem::create_directories(dir);
  return dir;
}

void open_or_throw(std::ofstream& out, const std::string& path) {
  out.open(path);
  if (!out) throw Error(path + ": cannot write");
}

nlohmann::json stage_json(const StageStats& s) { return {{"mean_ms", s.mean()}, {"p95_ms", s.percentile(95)}}; }

// The diagnostics' second_guess column: which of the map's extra guesses ran, and whether one was kept.
const char* guess_label(const FrameResult& r) {
  if (r.widened) return r.second_guess_kept ? "wide-kept" : "wide";
  if (r.second_guess_kept) return "kept";
  return r.second_guess_tried ? "tried" : "-";
}

}  // namespace

long peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;  // Linux reports KiB
}

RunWriter::RunWriter(const std::string& dir, const RunInfo& info, const std::string& config_yaml)
    : info_(info),
      dir_(created(dir)),
      config_path_((dir_ / (info.sequence + "_config.yaml")).string()),
      frames_path_((dir_ / (info.sequence + "_frames.txt")).string()),
      diagnostics_path_((dir_ / (info.sequence + "_diagnostics.tsv")).string()),
      summary_path_((dir_ / (info.sequence + "_summary.json")).string()),
      poses_((dir_ / (info.sequence + ".txt")).string(), info.format) {
  write_text_file(config_path_, config_yaml);
  open_or_throw(frames_, frames_path_);
  open_or_throw(diagnostics_, diagnostics_path_);
  diagnostics_ << "frame\tdegenerate_scan\tfront_end\tfallback\tmapped\tdegenerate_directions\tobservability"
                  "\tfit_fraction\tsecond_guess\tmap_points\tms_features\tms_front_end\tms_mapping"
                  "\tgate\tmeasured\tdeviation_m\tdeviation_deg\tbound_m\tbound_deg\tkinematic_bound_m\ttrusted"
                  "\tguesses\tkept\twhy\n";
}

void RunWriter::write_frame(std::size_t frame, double time, const Pose& T_out, const FrameResult& r,
                            const BinReadStats& read) {
  // Reported in the summary: hostile input must not pass silently.
  dropped_points_ += read.dropped_non_finite;
  degenerate_frames_ += r.degenerate ? 1 : 0;
  map_points_max_ = std::max(map_points_max_, r.map_points);
  poses_.write(T_out, time);
  frames_ << frame << '\n' << std::flush;
  char line[512];
  const GateRecord& g = r.gate;
  std::snprintf(line, sizeof line,
                "%zu\t%d\t%s\t%d\t%d\t%d\t%.4f\t%.3f\t%s\t%zu\t%.2f\t%.2f\t%.2f\t%s\t%s\t%.4f\t%.3f\t%.4f\t%.3f\t%.4f\t%d"
                "\t%d\t%s\t",
                frame,
                int(r.degenerate), to_string(r.front_end), int(r.fallback), int(r.mapped), r.degenerate_directions,
                r.observability, r.fit_fraction, guess_label(r), r.map_points, r.ms_features, r.ms_front_end,
                r.ms_mapping, to_string(g.decision), to_string(g.measured), g.deviation.metres, g.deviation.degrees,
                g.bound.metres, g.bound.degrees, g.kinematic_bound_m, int(g.trusted), g.guesses, g.kept.c_str());
  diagnostics_ << line << (g.why.empty() ? "-" : g.why) << '\n' << std::flush;
}

void RunWriter::write_summary(const OdometryPipeline& pipeline, double wall_s) {
  const PipelineTimings& t = pipeline.timings();
  const nlohmann::json summary = {
      {"sequence", info_.sequence}, {"frontend", info_.frontend}, {"skip", info_.skip},
      {"pose_format", to_string(info_.format)},
      {"frames", pipeline.frames()}, {"warnings", pipeline.warnings()}, {"fallbacks", pipeline.fallbacks()},
      {"ambiguous_placed_frames", pipeline.ambiguous_placed()},
      {"degenerate_frames", degenerate_frames_}, {"dropped_non_finite_points", dropped_points_},
      {"geometry_degenerate_frames", pipeline.geometry_degenerate()}, {"poor_fit_frames", pipeline.poor_fits()},
      {"map_points", pipeline.mapping().map().points()}, {"map_points_max", map_points_max_},
      {"map_evicted_cubes", pipeline.mapping().map().evicted_cubes()},
      {"second_guesses", pipeline.second_guesses()}, {"second_guesses_kept", pipeline.second_guesses_kept()},
      {"widened_frames", pipeline.widened()}, {"rescued_frames", pipeline.rescued()},
      {"any_side_frames", pipeline.any_side()}, {"two_step_frames", pipeline.two_step()},
      {"gate_decisions", pipeline.tally().decisions}, {"kept_guesses", pipeline.tally().kept},
      {"gate", {{"step_time_s", pipeline.gate().step_time_s()},
                {"deviation_bound_m", pipeline.gate().deviation_bound().metres},
                {"deviation_bound_deg", pipeline.gate().deviation_bound().degrees},
                {"kinematic_bound_m", pipeline.gate().kinematic_bound_m()}}},
      {"stages", {{"features", stage_json(t.features)}, {"front_end", stage_json(t.front_end)},
                  {"mapping", stage_json(t.mapping)}, {"total", stage_json(t.total)},
                  {"map_gather", stage_json(t.map_gather)},
                  {"map_refine", stage_json(t.map_refine)}, {"map_insert", stage_json(t.map_insert)}}},
      {"pipeline_hz", t.total.mean() > 0 ? 1000.0 / t.total.mean() : 0.0},
      {"wall_s", wall_s}, {"peak_rss_mib", peak_rss_mib()}};
  write_text_file(summary_path_, summary.dump(1) + "\n");
}

std::string RunWriter::files() const {
  return poses_.path() + " " + frames_path_ + " " + config_path_ + " " + summary_path_ + " " + diagnostics_path_;
}

}  // namespace sp
