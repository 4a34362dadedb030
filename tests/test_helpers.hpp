#pragma once
// Shared test utilities: temporary directories, the ../shared fixture root, and cloud alignment checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "common/kdtree.hpp"
#include "common/point_cloud.hpp"
#include "common/pose.hpp"

namespace sp::test {

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() / "sp_tests" /
             (std::string(info->test_suite_name()) + "_" + info->name() + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// ../shared/kitti when the fixtures are present, else empty.
inline std::string shared_kitti_root() {
  const std::filesystem::path p = std::filesystem::path(SP_SHARED_DIR) / "kitti";
  return std::filesystem::exists(p / "sequences" / "00" / "velodyne" / "000000.bin") ? p.string() : std::string();
}

// First frame i >= from such that every step of frames i .. i + length moves at least `min_step` metres and
// changes by at most `max_step_change` (steady driving); throws when the trajectory has none.
inline std::size_t first_steady_window(const std::vector<Pose>& T, std::size_t length, double min_step,
                                       double max_step_change, std::size_t from = 1) {
  auto step = [&](std::size_t i) { return (T[i].translation() - T[i - 1].translation()).norm(); };
  for (std::size_t i = std::max<std::size_t>(from, 1); i + length < T.size(); ++i) {
    bool ok = true;
    for (std::size_t k = i; k <= i + length && ok; ++k)
      ok = step(k) >= min_step && (k == i || std::abs(step(k) - step(k - 1)) <= max_step_change);
    if (ok) return i;
  }
  throw std::runtime_error("no steady window in the simulated route");
}

// Median nearest-neighbour distance from every `stride`-th point of `moving` (mapped by T_fixed_moving)
// to `fixed`, over points within `max_range` of the sensor.
inline double median_nn_distance(const PointCloud& fixed, const PointCloud& moving, const Pose& T_fixed_moving,
                                 int stride = 20, double max_range = 40.0) {
  KdTree tree;
  tree.build(fixed);
  std::vector<double> d;
  for (std::size_t i = 0; i < moving.size(); i += std::size_t(stride)) {
    const Eigen::Vector3d p = moving[i].xyzd();
    if (p.norm() > max_range) continue;
    const Eigen::Vector3f q = (T_fixed_moving * p).cast<float>();
    std::size_t idx;
    float d2;
    tree.knn(q, 1, &idx, &d2);
    d.push_back(std::sqrt(double(d2)));
  }
  if (d.empty()) return 1e9;
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace sp::test
