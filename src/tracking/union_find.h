#pragma once
// The union-find root with path halving, shared by ObjectDetection's passes (segments into
// groups, raised cells into parts). Internal to the library.

#include <cstdint>
#include <vector>

namespace predmap::detail {

inline std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace predmap::detail
