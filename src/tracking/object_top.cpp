// describeTop: an object's top (its height about the 5% highest cell, the share of its cells
// near it, and their centre), shared by ObjectDetection and ObjectSplitting.
#include <predmap/tracking/object_detection.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace predmap {

namespace {
// The highest of the cells' heights, in four running maxima (each cell's comparison would
// otherwise wait for the previous one's; a maximum is exact in any order).
float highestCell(const std::vector<Object::Cell>& cells) {
  float m[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
  const std::size_t n = cells.size();
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (std::size_t j = 0; j < 4; ++j) m[j] = std::max(m[j], cells[i + j].h);
  for (; i < n; ++i) m[0] = std::max(m[0], cells[i].h);
  return std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
}
// Objects of up to this many cells have their cells' bins on the stack (4 KiB).
constexpr std::size_t kMaxBinned = 4096;
}  // namespace

void describeTop(const GridGeometry& grid, float tolerance, Object& o) {
  if (o.cells.empty()) return;
  // The top's height: about the k-th highest cell (k = 5% of the cells), not the highest,
  // so that a spike of a few noisy cells cannot move the top elsewhere: the least bin of
  // 1 cm below the highest cell that holds, with the bins above it, k cells (cells more than
  // kBins cm below share the last bin). Nothing is allocated and nothing sorted.
  constexpr int kBins = 64;
  constexpr float kBin = 0.01f;
  const float highest = highestCell(o.cells);
  const std::size_t n = o.cells.size(), k = std::max<std::size_t>(1, n / 20);
  const Object::Cell* cells = o.cells.data();
  const auto binOf = [&](std::size_t j) {
    return static_cast<std::uint8_t>(std::min<float>(kBins - 1, (highest - cells[j].h) / kBin));
  };
  int bin = 0;
  if (n <= kMaxBinned) {
    // Each cell's bin (the divisions vectorize), then the cells up to bin b counted for
    // b = 0, 1, ... (a count vectorizes too; a top's cells are in its first bins).
    std::array<std::uint8_t, kMaxBinned> bins;
    for (std::size_t j = 0; j < n; ++j) bins[j] = binOf(j);
    for (; bin < kBins - 1; ++bin) {
      std::size_t up_to = 0;
      for (std::size_t j = 0; j < n; ++j) up_to += bins[j] <= bin;
      if (up_to >= k) break;
    }
  } else {
    // A histogram, its counts kept over runs of one bin in a register (an increment per cell
    // of the same counter would wait for the previous one).
    std::array<std::uint32_t, kBins> count{};
    std::size_t run_bin = 0;
    std::uint32_t run = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t b = binOf(j);
      if (b != run_bin) count[run_bin] += run, run_bin = b, run = 0;
      ++run;
    }
    count[run_bin] += run;
    std::size_t above = 0;
    while (bin < kBins - 1 && (above += count[static_cast<std::size_t>(bin)]) < k) ++bin;
  }
  const float top = highest - bin * kBin;
  // The top's centre from integer sums of the cells' offsets (exact for any count).
  std::int64_t at_top = 0, sum_dr = 0, sum_dc = 0;
  for (const Object::Cell& cell : o.cells) {
    const bool in = cell.h >= top - tolerance;
    at_top += in, sum_dr += in ? cell.dr : 0, sum_dc += in ? cell.dc : 0;
  }
  o.top_share = static_cast<float>(at_top) / static_cast<float>(o.cells.size());
  const double inv = 1.0 / static_cast<double>(at_top), res = grid.resolution();
  o.top_centre =
      Position(static_cast<float>(grid.origin().x() +
                                  (o.cell.col + static_cast<double>(sum_dc) * inv + 0.5) * res),
               static_cast<float>(grid.origin().y() +
                                  (o.cell.row + static_cast<double>(sum_dr) * inv + 0.5) * res));
}

}  // namespace predmap
