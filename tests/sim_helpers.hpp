#pragma once
// A short simulated KITTI-layout sequence for tests that run the apps or the readers on files.
#include <filesystem>
#include <string>

#include "simulator/simulator.hpp"

namespace sp::test {

// Writes ROOT/sequences/SEQ (and ROOT/poses/SEQ.txt): `frames` scans of the given profile, no progress bar.
// The `basic` level by default: its poses/ is the exact trajectory, which these tests compare with.
inline SequenceResult simulate_short_sequence(const std::filesystem::path& root, const std::string& seq,
                                              const std::string& profile, int frames,
                                              const std::string& realism = "basic") {
  SequenceRequest req;
  req.output_root = root.string();
  req.sequence = seq;
  req.config = load_simulator_config("", profile, realism);
  req.config.frames = frames;
  req.progress = false;
  return simulate_sequence(req);
}

}  // namespace sp::test
