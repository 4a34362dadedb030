#include "simulator/dataset.hpp"

#include <algorithm>
#include <cstdlib>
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
    sr.config = load_simulator_config(req.config_file, s.profile);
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

std::string default_simulation_root() { return SP_DEFAULT_SIM_ROOT; }

std::string resolve_dataset_root(const std::string& root_flag, const DatasetSourceConfig& cfg,
                                 const std::vector<std::string>& sequences, const std::string& who) {
  if (!root_flag.empty()) return root_flag;
  if (!cfg.kitti_root.empty()) return cfg.kitti_root;
  if (const char* env = std::getenv("SP_KITTI_ROOT"); env && *env) return env;
  const std::filesystem::path root = cfg.sim_cache_dir.empty() ? default_simulation_root() : cfg.sim_cache_dir;
  std::vector<std::string> missing;
  for (const auto& id : sequences)
    if (!std::filesystem::is_directory(root / "sequences" / id / "velodyne")) missing.push_back(id);
  if (!missing.empty()) {
    std::fprintf(stderr, "%s: no KITTI root given; simulating %zu sequence(s) (%d frames) under %s\n", who.c_str(),
                 missing.size(), cfg.sim_frames, root.c_str());
    DatasetRequest req;
    req.output_root = root.string();
    req.frames = cfg.sim_frames;
    req.seed = cfg.sim_seed;
    req.only = missing;
    simulate_dataset(req);
  }
  return root.string();
}

}  // namespace sp
