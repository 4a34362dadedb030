#include "matcher/pillars.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <omp.h>


namespace sp {

namespace {

// Points binned in an x-y grid over the key-points' bounding box (plus d): one pass over the scan (counting
// sort), several times cheaper than a k-d tree over the same points. Cells of d / 2, so that the cells a
// query visits (those whose nearest point is within d) cover 5.25 d^2 rather than a 3 x 3 of d's 9 d^2:
// near the sensor a pillar's square holds thousands of ground returns. Queries see the candidates in a
// fixed order and the caller orders them totally, so the result equals the tree's sorted radius search.
class PillarGrid {
 public:
  PillarGrid(const PointCloud& cloud, const Eigen::Matrix3Xf& kp, float d) : d_(d), cell_(d / 2) {
    Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (Eigen::Index i = 0; i < kp.cols(); ++i)
      if (kp.col(i).allFinite()) lo = lo.cwiseMin(kp.col(i).head<2>()), hi = hi.cwiseMax(kp.col(i).head<2>());
    if (!(lo.x() <= hi.x())) return;  // no finite key-point: an empty grid
    lo_ = lo.array() - d;
    hi = hi.array() + d;
    // A scan far larger than a LiDAR's reach would make too many cells: coarser cells then (reach_ grows so
    // that the visited cells still cover d).
    cell_ = std::max(cell_, (hi - lo_).maxCoeff() / float(kMaxCellsPerAxis));
    reach_ = int(std::ceil(d / cell_));
    nx_ = int(std::floor((hi.x() - lo_.x()) / cell_)) + 1;
    ny_ = int(std::floor((hi.y() - lo_.y()) / cell_)) + 1;
    start_.assign(std::size_t(nx_) * std::size_t(ny_) + 1, 0);
    std::vector<int> cell_of(cloud.size(), -1);
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      const int c = cell(cloud[k].x, cloud[k].y);
      if (c < 0) continue;
      cell_of[k] = c;
      ++start_[std::size_t(c) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    points_.resize(std::size_t(start_.back()));
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < cloud.size(); ++k)
      if (cell_of[k] >= 0) points_[std::size_t(fill[std::size_t(cell_of[k])]++)] = int(k);
  }

  // Points strictly within d of (x, y) in the x-y plane, as (index, squared distance), unsorted.
  void near(const PointCloud& cloud, float x, float y, std::vector<std::pair<int, float>>& hits) const {
    hits.clear();
    if (nx_ == 0 || !(std::isfinite(x) && std::isfinite(y))) return;
    const float fx = (x - lo_.x()) / cell_, fy = (y - lo_.y()) / cell_;
    const int cx = int(std::floor(fx)), cy = int(std::floor(fy));
    const float d2 = d_ * d_;
    // The squared distance (in cells) from the query to cell i's nearest edge along one axis.
    const auto gap = [](float f, int i) {
      const float g = f < float(i) ? float(i) - f : (f > float(i + 1) ? f - float(i + 1) : 0.f);
      return g * g;
    };
    const float c2 = cell_ * cell_;
    for (int ix = std::max(cx - reach_, 0); ix <= std::min(cx + reach_, nx_ - 1); ++ix) {
      const float gx = gap(fx, ix);
      for (int iy = std::max(cy - reach_, 0); iy <= std::min(cy + reach_, ny_ - 1); ++iy) {
        if ((gx + gap(fy, iy)) * c2 >= d2) continue;  // no point of this cell is within d
        const std::size_t c = std::size_t(ix) * std::size_t(ny_) + std::size_t(iy);
        for (int o = start_[c]; o < start_[c + 1]; ++o) {
          const int k = points_[std::size_t(o)];
          const float dx = x - cloud[std::size_t(k)].x, dy = y - cloud[std::size_t(k)].y;
          const float dist = dx * dx + dy * dy;
          if (dist < d2) hits.emplace_back(k, dist);
        }
      }
    }
  }

 private:
  int cell(float x, float y) const {
    const float fx = (x - lo_.x()) / cell_, fy = (y - lo_.y()) / cell_;
    if (!(fx >= 0.f && fy >= 0.f && fx < float(nx_) && fy < float(ny_))) return -1;  // also rejects NaN
    return int(fx) * ny_ + int(fy);
  }

  static constexpr int kMaxCellsPerAxis = 4096;
  float d_, cell_;
  int reach_ = 2;  // cells a side that a query visits
  Eigen::Vector2f lo_ = Eigen::Vector2f::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_;   // CSR offsets a cell
  std::vector<int> points_;  // point indices, cell by cell, scan order within a cell
};

}  // namespace

Eigen::MatrixXf pillar_features(const PointCloud& cloud, const Eigen::Matrix3Xf& keypoints, int max_points,
                                const PillarConfig& cfg, int threads) {
  constexpr int F = kPillarPointFeatures;
  const float d = float(cfg.radius);
  const Eigen::Index D = Eigen::Index(max_points) * F;
  if (keypoints.cols() == 0 || cloud.empty()) return Eigen::MatrixXf::Zero(D, keypoints.cols());
  Eigen::MatrixXf out(D, keypoints.cols());  // each column is written or zeroed below (no 2.8 MB memset)
  const PillarGrid grid(cloud, keypoints, d);

#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    std::vector<std::pair<int, float>> hits;
#pragma omp for schedule(dynamic, 16)
    for (Eigen::Index i = 0; i < keypoints.cols(); ++i) {
      const Eigen::Vector3f kp = keypoints.col(i);
      grid.near(cloud, kp.x(), kp.y(), hits);
      const int count = std::min(int(hits.size()), max_points);
      out.col(i).tail(D - Eigen::Index(count) * F).setZero();  // zero padding (Eq. 3)
      if (count == 0) continue;
      // The z nearest, nearest first (Eq. 2); ties by scan order, so the result does not depend on threads.
      const auto closer = [](const std::pair<int, float>& a, const std::pair<int, float>& b) {
        return a.second < b.second || (a.second == b.second && a.first < b.first);
      };
      // Selection then a sort of the z chosen: near the sensor thousands of candidates for z = 128.
      if (std::size_t(count) < hits.size()) std::nth_element(hits.begin(), hits.begin() + count - 1, hits.end(), closer);
      std::sort(hits.begin(), hits.begin() + count, closer);
      Eigen::Vector3f centre = Eigen::Vector3f::Zero();
      for (int o = 0; o < count; ++o) centre += cloud[std::size_t(hits[std::size_t(o)].first)].xyz();
      centre /= float(count);
      auto col = out.col(i);
      for (int o = 0; o < count; ++o) {
        const PointXYZI& p = cloud[std::size_t(hits[std::size_t(o)].first)];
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
