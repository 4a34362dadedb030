// libFuzzer target: the KITTI pose-file parser and sp_odom's frame-index file (data/kitti_io.hpp).
// Accepted poses are rigid and finite; accepted frame indices strictly increase.
#include <exception>

#include "data/kitti_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = sp::fuzz::write_input("poses", data, size);
  try {
    for (const sp::Pose& T : sp::read_poses(path))
      if (!sp::is_rigid(T.linear()) || !T.translation().allFinite()) __builtin_trap();
  } catch (const std::exception&) {
  }
  try {
    const std::vector<std::size_t> f = sp::read_frame_indices(path);
    for (std::size_t i = 1; i < f.size(); ++i)
      if (f[i] <= f[i - 1]) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
