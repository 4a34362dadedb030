#include "odometry/voxel_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace sp {
namespace {

// 21 bits a coordinate: +-2^20 voxels, i.e. +-200 km at a 0.2 m leaf, far beyond any KITTI drive.
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t(1) << (kKeyBits - 1);
constexpr std::uint64_t kKeyMask = (std::uint64_t(1) << kKeyBits) - 1;

using Keyed = std::pair<std::uint64_t, std::uint32_t>;  // (voxel key, point index)

// Sorts v[begin, end) by key, stably (LSD radix sort, a byte a pass): equal keys keep their order, so
// (key, index) pairs listed by ascending index end as sorting the pairs would leave them. A pass whose byte
// every key shares is skipped: a scan's voxel coordinates differ only in the low bits of their fields, so a
// few passes replace std::sort's n log n compares (a twentieth of a frame).
void sort_by_key(std::vector<Keyed>& v, std::size_t begin) {
  const std::size_t n = v.size() - begin;
  if (n < 2) return;
  constexpr int kPasses = 8, kBuckets = 256;
  std::vector<std::array<std::size_t, kBuckets>> count(kPasses);
  for (auto& c : count) c.fill(0);
  for (std::size_t i = begin; i < v.size(); ++i)
    for (int b = 0; b < kPasses; ++b) ++count[std::size_t(b)][(v[i].first >> (8 * b)) & 0xff];
  std::vector<Keyed> buffer(n);
  Keyed* src = v.data() + begin;
  Keyed* dst = buffer.data();
  for (int b = 0; b < kPasses; ++b) {
    const std::array<std::size_t, kBuckets>& c = count[std::size_t(b)];
    if (c[(src[0].first >> (8 * b)) & 0xff] == n) continue;  // every key has this byte
    std::array<std::size_t, kBuckets> offset;
    std::size_t sum = 0;
    for (int k = 0; k < kBuckets; ++k) offset[std::size_t(k)] = sum, sum += c[std::size_t(k)];
    for (std::size_t i = 0; i < n; ++i) dst[offset[(src[i].first >> (8 * b)) & 0xff]++] = src[i];
    std::swap(src, dst);
  }
  if (src != v.data() + begin) std::copy(src, src + n, v.data() + begin);
}

}  // namespace

Eigen::Vector3i voxel_of(const Eigen::Vector3f& p, double inv_leaf) {
  // Corrupt scans can hold finite but absurd coordinates (1e30 m): the cell index saturates at the key
  // range instead of overflowing the integer conversion (undefined behaviour) or wrapping into a near voxel.
  Eigen::Vector3i v;
  for (int a = 0; a < 3; ++a)
    v[a] = int(std::clamp(std::floor(double(p[a]) * inv_leaf), double(-kKeyOffset), double(kKeyOffset - 1)));
  return v;
}

std::uint64_t voxel_key(const Eigen::Vector3i& voxel) {
  auto field = [](int c) {
    return std::uint64_t(std::clamp(std::int64_t(c), -kKeyOffset, kKeyOffset - 1) + kKeyOffset) & kKeyMask;
  };
  return (field(voxel.x()) << (2 * kKeyBits)) | (field(voxel.y()) << kKeyBits) | field(voxel.z());
}

std::uint64_t voxel_key(const PointXYZI& p, double inv_leaf) { return voxel_key(voxel_of(p.xyz(), inv_leaf)); }

PointCloud voxel_downsample(const PointCloud& cloud, double leaf) {
  if (leaf <= 0.0 || cloud.empty()) return cloud;
  const double inv_leaf = 1.0 / leaf;
  std::vector<Keyed> keyed(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) keyed[i] = {voxel_key(cloud[i], inv_leaf), std::uint32_t(i)};
  // A map cube is filtered again after each insertion: its old points, one a voxel, come first and already in
  // key order (this function's output order). Only the rest is sorted, then merged: the same order as a
  // full sort, in a fraction of its time.
  const auto unsorted = std::is_sorted_until(keyed.begin(), keyed.end());
  sort_by_key(keyed, std::size_t(unsorted - keyed.begin()));
  std::inplace_merge(keyed.begin(), unsorted, keyed.end());

  PointCloud out;
  out.reserve(cloud.size() / 2);
  for (std::size_t begin = 0; begin < keyed.size();) {
    std::size_t end = begin;
    double sx = 0, sy = 0, sz = 0, si = 0;
    for (; end < keyed.size() && keyed[end].first == keyed[begin].first; ++end) {
      const PointXYZI& p = cloud[keyed[end].second];
      sx += p.x;
      sy += p.y;
      sz += p.z;
      si += p.intensity;
    }
    const double n = double(end - begin);
    out.push_back({float(sx / n), float(sy / n), float(sz / n), float(si / n)});
    begin = end;
  }
  return out;
}

}  // namespace sp
