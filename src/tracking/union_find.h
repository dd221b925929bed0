#pragma once
// The union-find root with path halving, shared by ObjectDetection's passes (segments into
// groups, raised cells into parts). Internal to the library.

#include <cstdint>
#include <vector>

namespace predmap::detail {

inline std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  // Path halving, without writing a parent that is already the root: most calls find a
  // root or a root's child, and a store of an unchanged value would make the next lookup
  // of that entry wait for it.
  std::uint32_t p = parent[x];
  while (p != x) {
    const std::uint32_t gp = parent[p];
    if (gp == p) return p;
    parent[x] = gp;
    x = gp;
    p = parent[x];
  }
  return x;
}

}  // namespace predmap::detail
