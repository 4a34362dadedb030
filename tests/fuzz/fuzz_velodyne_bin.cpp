// libFuzzer target: the velodyne .bin reader (data/kitti_io.hpp), 16-byte and 12-byte point formats.
#include <cmath>
#include <exception>

#include "data/kitti_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = sp::fuzz::write_input("bin", data, size);
  for (const sp::BinFormat format : {sp::BinFormat::xyzi, sp::BinFormat::xyz}) {
    try {
      sp::BinReadStats stats;
      const sp::PointCloud cloud = sp::read_velodyne_bin(path, format, &stats);
      // The documented contract: every point kept is finite, and kept + dropped = points in the file.
      for (const auto& p : cloud)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity))
          __builtin_trap();
      if (cloud.size() + stats.dropped_non_finite != stats.points_in_file) __builtin_trap();
    } catch (const std::exception&) {
    }
  }
  return 0;
}
