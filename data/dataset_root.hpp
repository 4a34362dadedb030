#pragma once
// Where a command's data comes from: a KITTI root (flag, config, or $SP_KITTI_ROOT), else the embedded
// default, the simulated KITTI-like set under the build tree (or `sim_cache_dir`). Resolving a root never
// writes anything: a command that falls back on the default simulates the missing sequences itself, saying
// so (simulator/dataset.hpp, simulate_missing).
#include <string>
#include <vector>

namespace sp {

constexpr int kDefaultDatasetFrames = 500;  // frames of a simulated default sequence (sp_simulate --dataset)

struct DatasetSourceConfig {
  std::string kitti_root;     // empty: $SP_KITTI_ROOT, else the simulated default
  std::string sim_cache_dir;  // empty: the build tree's sim_kitti
  int sim_frames = kDefaultDatasetFrames;  // frames of a generated sequence
  int sim_seed = 1;           // as sp_simulate --dataset --seed

  template <class V>
  void visit(V& v) {
    v("kitti_root", kitti_root);
    v("sim_cache_dir", sim_cache_dir);
    v("sim_frames", sim_frames, {1, 1000000});
    v("sim_seed", sim_seed, {0, 1000000});
  }
};

struct DatasetRoot {
  std::string root;
  bool simulated_default = false;    // no root was given: the embedded default
  std::vector<std::string> missing;  // with the default: requested sequences not there yet
};

// The root holding `sequences`: the flag, else the config's kitti_root, else $SP_KITTI_ROOT, else the
// simulated default, with the sequences it still lacks.
DatasetRoot resolve_dataset_root(const std::string& root_flag, const DatasetSourceConfig& config,
                                 const std::vector<std::string>& sequences);
std::string default_simulation_root();  // the build tree's sim_kitti

}  // namespace sp
