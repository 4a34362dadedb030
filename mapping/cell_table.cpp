#include "mapping/cell_table.hpp"

namespace sp {

CellPoints& CellTable::operator[](std::uint64_t key) {
  // At most half full: probe runs stay short.
  if (2 * (cells_.size() + 1) > keys_.size()) grow();
  std::size_t s = slot(key);
  for (; keys_[s] != kEmpty; s = (s + 1) & mask_)
    if (keys_[s] == key) return cells_[std::size_t(index_[s])];
  keys_[s] = key;
  index_[s] = int(cells_.size());
  cells_.emplace_back();
  return cells_.back();
}

void CellTable::grow() {
  const std::size_t capacity = keys_.empty() ? 64 : 2 * keys_.size();
  int bits = 0;
  while ((std::size_t(1) << bits) < capacity) ++bits;
  std::vector<std::uint64_t> old_keys = std::move(keys_);
  std::vector<int> old_index = std::move(index_);
  keys_.assign(capacity, kEmpty);
  index_.assign(capacity, -1);
  mask_ = capacity - 1;
  shift_ = 64 - bits;
  for (std::size_t i = 0; i < old_keys.size(); ++i) {
    if (old_keys[i] == kEmpty) continue;
    std::size_t s = slot(old_keys[i]);
    while (keys_[s] != kEmpty) s = (s + 1) & mask_;
    keys_[s] = old_keys[i];
    index_[s] = old_index[i];
  }
}

void CellTable::clear() {
  keys_.clear();
  index_.clear();
  cells_.clear();
  mask_ = 0;
  shift_ = 64;
}

}  // namespace sp
