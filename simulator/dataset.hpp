#pragma once
// The simulated KITTI-like odometry set: sequences 00-10 with KITTI's character (profile, speed, length),
// split into training 00-06 and test 07-10 as in the paper.
#include <string>
#include <vector>

#include "simulator/sim_config.hpp"

namespace sp {

struct DatasetSequence {
  std::string id;
  std::string profile;
  int kitti_frames;   // the real sequence's length
  bool train;         // 00-06 train, 07-10 test (the paper's odometry split)
};

const std::vector<DatasetSequence>& kitti_like_sequences();

struct DatasetRequest {
  std::string output_root;
  int frames = 0;                 // frames a sequence; 0: the default short length (or KITTI's with full)
  bool full = false;              // KITTI's real lengths
  int seed = 1;
  std::string kitti_poses_dir;    // optional: drive each sequence along the real poses/NN.txt
  std::string config_file;        // optional simulator YAML (sensor and overrides)
  std::vector<std::string> only;  // optional subset of sequence ids
  bool progress = true;
};

constexpr int kDefaultDatasetFrames = 500;

// Writes every sequence; returns the number written. Sequences are seeded by (seed, id).
int simulate_dataset(const DatasetRequest& request);

// Where a command's data comes from: a KITTI root (flag, config, or $SP_KITTI_ROOT), else the embedded
// default, the simulated KITTI-like set under the build tree (or `sim_cache_dir`), generated on demand.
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

// The dataset root holding `sequences` (each simulated first when the default is used and it is missing).
std::string resolve_dataset_root(const std::string& root_flag, const DatasetSourceConfig& config,
                                 const std::vector<std::string>& sequences, const std::string& who);
std::string default_simulation_root();

}  // namespace sp
