// The project's k-d tree (common/kdtree.hpp) against brute force: k nearest, and k nearest within a bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "common/kdtree.hpp"

namespace {

TEST(KdTree, NearestAndNearestWithinABoundMatchBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  sp::PointCloud cloud(3000);
  for (auto& p : cloud) p = {u(rng), u(rng), 0.1f * u(rng), 0.f};
  sp::KdTree tree;
  tree.build(cloud);
  ASSERT_EQ(tree.size(), cloud.size());
  constexpr std::size_t k = 5;
  int partial = 0, none = 0;
  for (int q = 0; q < 300; ++q) {
    // Queries inside the cloud and beyond it (up to 10 m off), so that the bound leaves 0 .. k points.
    const Eigen::Vector3f x(1.5f * u(rng), 1.5f * u(rng), 0.5f * u(rng));
    std::vector<std::pair<float, std::size_t>> all;
    for (std::size_t i = 0; i < cloud.size(); ++i) all.push_back({(cloud[i].xyz() - x).squaredNorm(), i});
    std::sort(all.begin(), all.end());
    std::size_t idx[k], idx_within[k];
    float d2[k], d2_within[k];
    ASSERT_EQ(tree.knn(x, k, idx, d2), k);
    for (std::size_t j = 0; j < k; ++j) {
      EXPECT_EQ(idx[j], all[j].second);
      EXPECT_FLOAT_EQ(d2[j], all[j].first);
    }
    const double bound = 1.0;
    const std::size_t expected = std::size_t(std::count_if(all.begin(), all.begin() + k, [&](const auto& a) {
      return a.first < bound;
    }));
    const std::size_t got = tree.knn_within(x, k, bound, idx_within, d2_within);
    ASSERT_EQ(got, expected) << "query " << q;
    for (std::size_t j = 0; j < got; ++j) {
      EXPECT_EQ(idx_within[j], idx[j]);
      EXPECT_EQ(d2_within[j], d2[j]);
    }
    partial += got > 0 && got < k;
    none += got == 0;
  }
  EXPECT_GT(partial, 10);  // the bound was exercised both ways
  EXPECT_GT(none, 10);
}

TEST(KdTree, EmptyTreeFindsNothing) {
  sp::KdTree tree;
  tree.build(sp::PointCloud{});
  std::size_t idx[1];
  float d2[1];
  EXPECT_EQ(tree.knn(Eigen::Vector3f::Zero(), 1, idx, d2), 0u);
  EXPECT_EQ(tree.knn_within(Eigen::Vector3f::Zero(), 1, 1.0, idx, d2), 0u);
}

}  // namespace
