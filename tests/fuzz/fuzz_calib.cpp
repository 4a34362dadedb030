// libFuzzer target: the KITTI calib.txt parser (data/kitti_io.hpp). An accepted Tr must be rigid.
#include <exception>

#include "data/kitti_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = sp::fuzz::write_input("calib", data, size);
  try {
    const sp::Calibration c = sp::read_calib(path);
    if (!sp::is_rigid(c.Tr.linear()) || !c.Tr.translation().allFinite()) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
