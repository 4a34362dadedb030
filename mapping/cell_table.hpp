#pragma once
// The search cells of one cube of the map (mapping/cube_map.hpp): cell key -> the cell's points.
//
// Open addressing with linear probing over a power-of-two table, the slot from a multiplicative hash:
// a lookup is a multiply, a shift and (mostly) one probe. std::unordered_map, which this replaces, took a
// 64-bit division and two dependent pointer loads a lookup, a fifth of the neighbour search.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sp {

// A cell's points, one array a coordinate, so that the distances of a run of points are computed four
// (SSE) at a time. Copies: a search reads them in a row instead of across the cube's cloud. `view`: per
// point, the index of the sensor position it was seen from (CubeMap::viewpoint; kNoView: not known).
struct CellPoints {
  static constexpr std::uint32_t kNoView = ~std::uint32_t(0);
  std::vector<float> x, y, z;
  std::vector<std::uint32_t> view;
  void push_back(const Eigen::Vector3f& p, std::uint32_t seen_from = kNoView) {
    x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z()), view.push_back(seen_from);
  }
  std::size_t size() const { return x.size(); }
};

class CellTable {
 public:
  // The cell's points, nullptr when it has none.
  const CellPoints* find(std::uint64_t key) const {
    if (cells_.empty()) return nullptr;
    for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
      if (keys_[s] == key) return &cells_[std::size_t(index_[s])];
      if (keys_[s] == kEmpty) return nullptr;
    }
  }
  // The cell's points, added (empty) when it has none.
  CellPoints& operator[](std::uint64_t key);
  void clear();
  std::size_t size() const { return cells_.size(); }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);  // voxel_key uses 63 bits
  std::size_t slot(std::uint64_t key) const { return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_); }
  void grow();

  std::vector<std::uint64_t> keys_;  // kEmpty: a free slot
  std::vector<int> index_;           // into cells_
  std::vector<CellPoints> cells_;
  std::size_t mask_ = 0;
  int shift_ = 64;
};

}  // namespace sp
