#pragma once
// VoxelTable: a value per OcTree voxel key in one flat array (open addressing, linear
// probing, deletion by backward shift, so no tombstones), for GlobalMap's measured heights.
// std::unordered_map kept each entry in a node of its own, anywhere on the heap: with the
// caches cold after a frame's other work (the demo writes images between cycles), an
// integration's 4 000 lookups were misses through a bucket and a node each. Here
// neighbouring voxels share cache lines (home) and the integration asks for the lines of
// the lookups ahead (prefetch): the demo's mapping stage 0.30 -> 0.22 ms a cycle (with warm
// caches, BM_GlobalMapUpdate, no change).
#include <cstddef>
#include <cstdint>  // before OcTreeKey.h, which uses uint16_t without including it
#include <utility>
#include <vector>

#include <octomap/OcTreeKey.h>

namespace predmap::detail {

template <typename Value>
class VoxelTable {
public:
  std::size_t size() const { return size_; }

  Value* find(const octomap::OcTreeKey& key) {
    const std::size_t i = locate(pack(key));
    return i == kAbsent ? nullptr : &slots_[i].value;
  }
  const Value* find(const octomap::OcTreeKey& key) const {
    const std::size_t i = locate(pack(key));
    return i == kAbsent ? nullptr : &slots_[i].value;
  }

  /// The key's value, inserted as Value() if absent. Growing moves the values: a pointer or
  /// reference into the table holds only until the next insertion.
  Value& operator[](const octomap::OcTreeKey& key) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    const std::uint64_t k = pack(key);
    for (std::size_t i = home(k);; i = (i + 1) & mask()) {
      Slot& s = slots_[i];
      if (s.key == k) return s.value;
      if (s.key == kEmpty) {
        s.key = k;
        s.value = Value();
        ++size_;
        return s.value;
      }
    }
  }

  /// Asks for the cache line where the key's lookup starts.
  void prefetch(const octomap::OcTreeKey& key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[home(pack(key))]);
  }

  /// Removes the key; false if it was absent.
  bool erase(const octomap::OcTreeKey& key) {
    std::size_t hole = locate(pack(key));
    if (hole == kAbsent) return false;
    // Backward shift: each later entry of the run that may sit in the hole (its home is not
    // cyclically within (hole, j]) moves into it, and its place becomes the hole.
    for (std::size_t j = (hole + 1) & mask(); slots_[j].key != kEmpty; j = (j + 1) & mask()) {
      const std::size_t h = home(slots_[j].key);
      if (((j - h) & mask()) >= ((j - hole) & mask())) {
        slots_[hole] = slots_[j];
        hole = j;
      }
    }
    slots_[hole].key = kEmpty;
    --size_;
    return true;
  }

  /// f(key, value&) for every entry, in no particular order.
  template <typename F>
  void forEach(F&& f) {
    for (Slot& s : slots_)
      if (s.key != kEmpty) f(unpack(s.key), s.value);
  }
  template <typename F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_)
      if (s.key != kEmpty) f(unpack(s.key), s.value);
  }

private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no packed key has bit 63
  static constexpr std::size_t kAbsent = ~std::size_t{0};
  struct Slot {
    std::uint64_t key = kEmpty;
    Value value{};
  };
  static std::uint64_t pack(const octomap::OcTreeKey& k) {
    return std::uint64_t{k[0]} | std::uint64_t{k[1]} << 16 | std::uint64_t{k[2]} << 32;
  }
  static octomap::OcTreeKey unpack(std::uint64_t k) {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(k & 0xffff),
                              static_cast<octomap::key_type>(k >> 16 & 0xffff),
                              static_cast<octomap::key_type>(k >> 32 & 0xffff));
  }
  std::size_t mask() const { return slots_.size() - 1; }
  // A 4 x 4 x 4 block of voxels has 64 consecutive slots (x fastest), and the blocks are
  // spread over the table by Fibonacci hashing (their key times 2^64 / phi, top bits). So
  // the lookups of neighbouring voxels (an integration walks its columns row by row) share
  // cache lines, while no large region of the map crowds one part of the table.
  std::size_t home(std::uint64_t k) const {
    const std::uint64_t x = k & 0xffff, y = k >> 16 & 0xffff, z = k >> 32 & 0xffff;
    const std::uint64_t block = x >> 2 | (y >> 2) << 14 | (z >> 2) << 28;
    const std::uint64_t within = (x & 3) | (y & 3) << 2 | (z & 3) << 4;
    return static_cast<std::size_t>((block * 0x9E3779B97F4A7C15ull) >> (shift_ + 6) << 6 | within);
  }
  std::size_t locate(std::uint64_t k) const {
    if (size_ == 0) return kAbsent;
    for (std::size_t i = home(k);; i = (i + 1) & mask()) {
      if (slots_[i].key == k) return i;
      if (slots_[i].key == kEmpty) return kAbsent;
    }
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    const std::size_t capacity = old.empty() ? 1024 : 2 * old.size();
    slots_.assign(capacity, Slot());
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    for (const Slot& s : old) {
      if (s.key == kEmpty) continue;
      std::size_t i = home(s.key);
      while (slots_[i].key != kEmpty) i = (i + 1) & mask();
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;  // a power of two of them, at most half full
  std::size_t size_ = 0;
  int shift_ = 64;  // 64 - log2(slots_.size()); at least 1024 slots, so shift_ + 6 < 64
};

}  // namespace predmap::detail
