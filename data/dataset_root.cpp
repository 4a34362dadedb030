#include "data/dataset_root.hpp"

#include <cstdlib>
#include <filesystem>

namespace sp {

std::string default_simulation_root() { return SP_DEFAULT_SIM_ROOT; }

DatasetRoot resolve_dataset_root(const std::string& root_flag, const DatasetSourceConfig& cfg,
                                 const std::vector<std::string>& sequences) {
  DatasetRoot r;
  if (!root_flag.empty()) r.root = root_flag;
  else if (!cfg.kitti_root.empty()) r.root = cfg.kitti_root;
  else if (const char* env = std::getenv("SP_KITTI_ROOT"); env && *env) r.root = env;
  if (!r.root.empty()) return r;
  r.simulated_default = true;
  const std::filesystem::path root = cfg.sim_cache_dir.empty() ? default_simulation_root() : cfg.sim_cache_dir;
  r.root = root.string();
  for (const auto& id : sequences)
    if (!std::filesystem::is_directory(root / "sequences" / id / "velodyne")) r.missing.push_back(id);
  return r;
}

}  // namespace sp
