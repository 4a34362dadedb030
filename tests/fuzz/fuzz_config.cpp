// libFuzzer target: the YAML config loader (common/config.hpp) with the odometry pipeline's config, the
// largest tree of keys and ranges (sp_odom's --config).
#include <exception>
#include <string>

#include "common/config.hpp"
#include "pipeline/odometry_pipeline.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    sp::ConfigReader reader =
        sp::ConfigReader::from_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    sp::PipelineConfig cfg;
    cfg.visit(reader);
    reader.finish();
    (void)sp::config_to_yaml(cfg);  // an accepted config must be writable again
  } catch (const std::exception&) {
  }
  return 0;
}
