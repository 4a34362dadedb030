// libFuzzer target: the KITTI times.txt parser (data/kitti_io.hpp). Accepted times are finite and
// non-decreasing.
#include <cmath>
#include <exception>

#include "data/kitti_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = sp::fuzz::write_input("times", data, size);
  try {
    const std::vector<double> t = sp::read_times(path);
    for (std::size_t i = 0; i < t.size(); ++i)
      if (!std::isfinite(t[i]) || (i > 0 && t[i] < t[i - 1])) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
