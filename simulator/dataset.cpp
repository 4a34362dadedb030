#include "simulator/dataset.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "simulator/simulator.hpp"

namespace sp {

const std::vector<DatasetSequence>& kitti_like_sequences() {
  // Profiles follow the character of the real drives: 00/07 urban, 01 highway, 02/03/09/10 country roads,
  // 04-06/08 residential streets.
  static const std::vector<DatasetSequence> seqs = {
      {"00", "urban", 4541, true},        {"01", "highway", 1101, true},    {"02", "country", 4661, true},
      {"03", "country", 801, true},       {"04", "residential", 271, true}, {"05", "residential", 2761, true},
      {"06", "residential", 1101, true},  {"07", "urban", 1101, false},     {"08", "residential", 4071, false},
      {"09", "country", 1591, false},     {"10", "country", 1201, false},
  };
  return seqs;
}

int simulate_dataset(const DatasetRequest& req) {
  for (const auto& id : req.only)
    if (std::none_of(kitti_like_sequences().begin(), kitti_like_sequences().end(),
                     [&](const DatasetSequence& s) { return s.id == id; }))
      throw Error("dataset: unknown sequence '" + id + "' (expected 00-10)");
  int written = 0;
  for (const auto& s : kitti_like_sequences()) {
    if (!req.only.empty() && std::find(req.only.begin(), req.only.end(), s.id) == req.only.end()) continue;
    SequenceRequest sr;
    sr.output_root = req.output_root;
    sr.sequence = s.id;
    sr.config = load_simulator_config(req.config_file, s.profile, req.realism);
    sr.config.frames = req.frames > 0 ? req.frames : (req.full ? s.kitti_frames : std::min(kDefaultDatasetFrames, s.kitti_frames));
    sr.config.seed = req.seed * 100 + std::stoi(s.id);
    sr.progress = req.progress;
    if (!req.kitti_poses_dir.empty()) {
      const auto p = std::filesystem::path(req.kitti_poses_dir) / (s.id + ".txt");
      if (!std::filesystem::exists(p)) throw Error(p.string() + ": no KITTI pose file for sequence " + s.id);
      sr.poses_file = p.string();
    }
    const SequenceResult r = simulate_sequence(sr);
    std::printf("sequence %s (%s, %s): %zu frames, %.0f m, %.1f s\n", s.id.c_str(), s.profile.c_str(),
                s.train ? "train" : "test", r.frames, r.route_length_m, r.seconds_world + r.seconds_scans);
    std::fflush(stdout);
    ++written;
  }
  return written;
}

void simulate_missing(const DatasetRoot& source, const DatasetSourceConfig& cfg, const std::string& who) {
  if (!source.simulated_default || source.missing.empty()) return;
  std::fprintf(stderr, "%s: no KITTI root given; simulating %zu sequence(s) (%d frames) under %s\n", who.c_str(),
               source.missing.size(), cfg.sim_frames, source.root.c_str());
  DatasetRequest req;
  req.output_root = source.root;
  req.frames = cfg.sim_frames;
  req.seed = cfg.sim_seed;
  req.only = source.missing;
  simulate_dataset(req);
}

}  // namespace sp
