#pragma once
// The simulated KITTI-like odometry set: sequences 00-10 with KITTI's character (profile, speed, length),
// split into training 00-06 and test 07-10 as in the paper.
#include <string>
#include <vector>

#include "data/dataset_root.hpp"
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
  std::string realism;            // optional realism level over the config's (clean | basic | kitti)
  std::vector<std::string> only;  // optional subset of sequence ids
  bool progress = true;
};

// Writes every sequence; returns the number written. Sequences are seeded by (seed, id).
int simulate_dataset(const DatasetRequest& request);

// Simulates the sequences the embedded default still lacks (DatasetRoot::missing), announcing it on stderr
// as `who`; nothing for a given root.
void simulate_missing(const DatasetRoot& source, const DatasetSourceConfig& config, const std::string& who);

}  // namespace sp
