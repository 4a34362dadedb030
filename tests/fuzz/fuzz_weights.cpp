// libFuzzer target: the weight loader, safetensors parsing (matcher/safetensors.hpp) and the network's
// name / shape / metadata checks (StickyPillarsNet, matcher/model.hpp).
#include <exception>

#include "matcher/model.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = sp::fuzz::write_input("weights", data, size);
  try {
    const sp::SafeTensors st = sp::read_safetensors(path);
    const sp::StickyPillarsNet net(st);
    (void)net;
  } catch (const std::exception&) {
  }
  return 0;
}
