#include "matcher/pillars.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <omp.h>

#include "matcher/kdtree.hpp"

namespace sp {

namespace {

// Only points near some key-point can enter a pillar: a coarse x-y occupancy grid around the key-points
// keeps the k-d tree small (its build is most of this stage). Cells of d / kCellsPerRadius: a point within d
// of a key-point lies at most kCellsPerRadius cells away on each axis; finer cells admit fewer extra points.
constexpr int kCellsPerRadius = 2;

std::vector<int> points_near_keypoints(const PointCloud& cloud, const Eigen::Matrix3Xf& kp, float d) {
  std::vector<int> near;
  if (kp.cols() == 0) return near;
  const float cell = d / float(kCellsPerRadius);
  const int reach = kCellsPerRadius;
  const Eigen::Vector2f lo = kp.topRows<2>().rowwise().minCoeff().array() - 2 * d;
  const Eigen::Vector2f hi = kp.topRows<2>().rowwise().maxCoeff().array() + 2 * d;
  const int nx = int(std::ceil((hi.x() - lo.x()) / cell)) + 1, ny = int(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  std::vector<char> occupied(std::size_t(nx) * std::size_t(ny), 0);
  for (Eigen::Index i = 0; i < kp.cols(); ++i) {
    const int cx = int((kp(0, i) - lo.x()) / cell), cy = int((kp(1, i) - lo.y()) / cell);
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy)
        occupied[std::size_t(cx + dx) * std::size_t(ny) + std::size_t(cy + dy)] = 1;
  }
  near.reserve(cloud.size() / 2);
  for (int k = 0; k < int(cloud.size()); ++k) {
    const float x = cloud[k].x, y = cloud[k].y;
    if (!(x >= lo.x() && x < hi.x() && y >= lo.y() && y < hi.y())) continue;
    if (occupied[std::size_t((x - lo.x()) / cell) * std::size_t(ny) + std::size_t((y - lo.y()) / cell)])
      near.push_back(k);
  }
  return near;
}

}  // namespace

Eigen::MatrixXf pillar_features(const PointCloud& cloud, const Eigen::Matrix3Xf& keypoints, int max_points,
                                const PillarConfig& cfg, int threads) {
  constexpr int F = kPillarPointFeatures;
  const float d = float(cfg.radius);
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(Eigen::Index(max_points) * F, keypoints.cols());
  const std::vector<int> near = points_near_keypoints(cloud, keypoints, d);
  if (near.empty()) return out;
  Eigen::Matrix<float, 2, Eigen::Dynamic> xy(2, Eigen::Index(near.size()));
  for (std::size_t i = 0; i < near.size(); ++i) xy.col(Eigen::Index(i)) << cloud[near[i]].x, cloud[near[i]].y;
  ColumnPointsAdaptor<2> adaptor{&xy};
  ColumnKdTree<2> tree(2, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(std::size_t(cfg.leaf_size)));
  tree.buildIndex();

  const nanoflann::SearchParams params(32, 0.f, true);  // sorted: the z nearest come first (Eq. 2)
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    std::vector<std::pair<std::size_t, float>> hits;
#pragma omp for schedule(dynamic, 16)
    for (Eigen::Index i = 0; i < keypoints.cols(); ++i) {
      const Eigen::Vector3f kp = keypoints.col(i);
      hits.clear();
      tree.radiusSearch(kp.data(), d * d, hits, params);
      const int count = std::min(int(hits.size()), max_points);
      if (count == 0) continue;
      Eigen::Vector3f centre = Eigen::Vector3f::Zero();
      for (int o = 0; o < count; ++o) centre += cloud[near[hits[std::size_t(o)].first]].xyz();
      centre /= float(count);
      auto col = out.col(i);
      for (int o = 0; o < count; ++o) {
        const PointXYZI& p = cloud[near[hits[std::size_t(o)].first]];
        const Eigen::Vector3f x = p.xyz();
        auto f = col.segment<F>(Eigen::Index(o) * F);
        f.head<3>() = x;
        f(3) = p.intensity;
        f.segment<3>(4) = x - centre;
        f(7) = x.norm();
        f.segment<3>(8) = x - kp;
      }
    }
  }
  return out;
}

}  // namespace sp
