// ObjectDetection's raised cells into parts: touching raised cells joined (union-find over
// 4-neighbours, steps kept apart), parts split at saddles between two peaks, the low cells
// given to the nearest part by a breadth-first search, and low fringe parts given to their
// group's largest part.
#include "union_find.h"

#include <predmap/tracking/object_detection.h>

#include <algorithm>
#include <cmath>

namespace predmap {

using detail::findRoot;

void ObjectDetection::linkRaisedCells(const SegmentationResult& seg, std::uint32_t support) {
  const std::uint32_t cols = static_cast<std::uint32_t>(seg.labels.geometry().cols()),
                      pcols = slot_cols_;
  const std::uint32_t* l = seg.labels.data().data();
  const auto count = static_cast<std::uint32_t>(cand_.size());
  ring_.clear();  // reserved by markCandidates
  queue_.clear();
  // Raised cells connect to raised 4-neighbours (looking right and down from each finds
  // every pair). A root is the smallest index of its tree (the later root goes under the
  // earlier), so every parent precedes its child and one pass in index order flattens the
  // trees (connectRaisedCells).
  for (std::uint32_t k = 0; k < count; ++k) {
    const Candidate& ck = cand_[k];
    if (!ck.raised) continue;
    std::uint32_t a = findRoot(parent_, k);
    const auto join = [&](std::uint32_t s) {
      if (!(s & kRaised)) return;
      const std::uint32_t j = s & ~kRaised;
      if (isStep(k, j)) {
        steps_.push_back({k, j});
        return;
      }
      const std::uint32_t b = findRoot(parent_, j);
      if (a < b)
        parent_[b] = a;
      else if (b < a)
        parent_[a] = b, a = b;
    };
    const std::uint32_t right = slot_[ck.p + 1], down = slot_[ck.p + pcols];
    join(right);
    join(down);
    // Diagonal neighbours below (each pair found once) join across an unseen corner; looked
    // at only where the right or left neighbour and the one below are not raised.
    if (!((right | down) & kRaised)) join(diagonalBridge(ck.p, ck.cell, pcols, 1u));
    if (!((slot_[ck.p - 1] | down) & kRaised)) join(diagonalBridge(ck.p, ck.cell, pcols, ~0u));
    // The support's cells beside it join the ring; beside a low cell it seeds the search.
    bool beside_low = false;
    const auto look = [&](std::uint32_t p, std::uint32_t i, std::uint32_t r, std::uint32_t c) {
      std::uint32_t& s = slot_[p];
      if (s == kEmpty && support != 0 && l[i] == support) {
        s = count + static_cast<std::uint32_t>(ring_.size());
        ring_.push_back({i, p, r, c, ck.segment});
      }
      beside_low = beside_low || s < kBorder;
    };
    look(ck.p + 1, ck.cell + 1, ck.r, ck.c + 1);
    look(ck.p - 1, ck.cell - 1, ck.r, ck.c - 1);
    look(ck.p + pcols, ck.cell + cols, ck.r + 1, ck.c);
    look(ck.p - pcols, ck.cell - cols, ck.r - 1, ck.c);
    if (beside_low) queue_.push_back(k);
  }
}

float ObjectDetection::tallPartsTop() {
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size());
  if (!may_split_) return -INFINITY;  // no segment group spans valley_depth, so no part does
  part_low_.resize(n);
  // Summed over runs of one root in registers (a read-modify-write per cell of the same
  // root's entry waits for the previous one); a root comes before its cells.
  std::uint32_t run = kNone;
  float run_top = 0.f, run_low = 0.f;
  const auto flush = [&] {
    if (run == kNone) return;
    part_top_[run] = std::max(part_top_[run], run_top);
    part_low_[run] = std::min(part_low_[run], run_low);
  };
  for (std::uint32_t k = 0; k < n; ++k) {
    const Candidate& ck = cand_[k];
    if (!ck.raised) continue;
    const std::uint32_t root = parent_[k];
    const float above = above_[k];
    if (root == k) part_top_[k] = part_low_[k] = above;
    if (root != run) {
      flush();
      run = root, run_top = run_low = above;
    }
    run_top = std::max(run_top, above);
    run_low = std::min(run_low, above);
  }
  flush();
  float top = -INFINITY;
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_[k].raised && parent_[k] == k && isTallPart(k)) top = std::max(top, part_top_[k]);
  return top;
}

void ObjectDetection::splitAtSaddles() {
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size()), pcols = slot_cols_;
  // Only a part whose top rises valley_depth above its own lowest raised cell can hold two
  // peaks with a saddle between them (the saddle is one of its cells, a peak at most its
  // top): those parts' cells are joined again, from the highest down. A flat top skips it.
  // (parent_[k] is k's root here: connectRaisedCells flattened the trees.)
  const float top = tallPartsTop();
  if (top == -INFINITY) return;
  // A counting sort of the tall parts' cells on 1 cm bins, highest first (cells over 5 m
  // share the top bin: a grid handed in directly may hold any finite height).
  constexpr float kBin = 0.01f, kCap = 5.f;
  const std::uint32_t bins = static_cast<std::uint32_t>(std::min(top, kCap) / kBin) + 2;
  const auto binOf = [&](float above) {
    const auto bin = static_cast<std::uint32_t>(std::clamp(above, 0.f, kCap) / kBin);
    return bins - 1 - std::min(bins - 1, bin);
  };
  bin_start_.assign(bins + 1, 0u);
  by_height_.clear();
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_[k].raised && isTallPart(parent_[k])) {
      ++bin_start_[binOf(above_[k]) + 1];
      by_height_.push_back(k);
    }
  for (std::uint32_t b = 0; b < bins; ++b) bin_start_[b + 1] += bin_start_[b];
  order_.resize(by_height_.size());
  for (const std::uint32_t k : by_height_) order_[bin_start_[binOf(above_[k])]++] = k;
  for (const std::uint32_t k : by_height_) parent_[k] = kNone;
  // Each cell joins the part of a placed neighbour; two parts that meet at it join unless
  // both peaks rise valley_depth above it and both cover min_area (two people side by
  // side). A root is its part's highest cell, so its height is the part's peak.
  const float min_cells = params_.min_area / cell_area_;  // part_cells_ here: cells placed per root
  for (const std::uint32_t k : order_) {
    const Candidate& ck = cand_[k];
    std::uint32_t a = kNone;  // k's part, once it joined one
    parent_[k] = k;
    part_cells_[k] = 1;
    for (const std::uint32_t s :
         {slot_[ck.p + 1], slot_[ck.p - 1], slot_[ck.p + pcols], slot_[ck.p - pcols],
          diagonalBridge(ck.p, ck.cell, pcols, 1u), diagonalBridge(ck.p, ck.cell, pcols, ~0u),
          diagonalBridge(ck.p, ck.cell, 0u - pcols, 1u),
          diagonalBridge(ck.p, ck.cell, 0u - pcols, ~0u)}) {
      if (!(s & kRaised)) continue;
      const std::uint32_t j = s & ~kRaised;
      if (parent_[j] == kNone || isStep(k, j)) continue;
      const std::uint32_t b = findRoot(parent_, j);
      if (b == a) continue;
      if (a == kNone) {  // k joins its first placed neighbour's part
        parent_[k] = b;
        ++part_cells_[b];
        a = b;
        continue;
      }
      if (std::min(above_[a], above_[b]) - above_[k] >= params_.valley_depth &&
          part_cells_[a] >= min_cells && part_cells_[b] >= min_cells)
        continue;  // a saddle: k stays with a
      const std::uint32_t hi = above_[a] >= above_[b] ? a : b, lo = hi == a ? b : a;
      parent_[lo] = hi;
      part_cells_[hi] += part_cells_[lo];
      a = hi;
    }
  }
  for (const std::uint32_t k : order_) parent_[k] = findRoot(parent_, k);
}

void ObjectDetection::connectRaisedCells() {
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size()), pcols = slot_cols_;
  // linkRaisedCells joined the raised cells with every parent before its child: one pass in
  // index order flattens the trees; after it, parent_[k] is k's root for every placed cell.
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_[k].raised) parent_[k] = parent_[parent_[k]];
  part_cells_.resize(n);
  part_top_.resize(n);
  if (params_.valley_depth > 0.f) splitAtSaddles();
  stepped_.assign(n, 0);
  roots_.clear();
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_[k].raised && parent_[k] == k) {
      part_cells_[k] = 0, part_top_[k] = -INFINITY;
      roots_.push_back(k);
    }
  // The parts' cells and heights, summed over runs of one root in registers (a
  // read-modify-write per cell of the same counter waits for the previous one).
  std::uint32_t run_root = kNone, run_cells = 0;
  float run_top = -INFINITY;
  auto flush = [&] {
    if (run_root == kNone) return;
    part_cells_[run_root] += run_cells;
    part_top_[run_root] = std::max(part_top_[run_root], run_top);
  };
  const auto count = [&](std::uint32_t k) {
    const std::uint32_t root = parent_[k];
    if (root != run_root) {
      flush();
      run_root = root, run_cells = 0, run_top = -INFINITY;
    }
    ++run_cells;
    run_top = std::max(run_top, above_[k]);
  };
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_[k].raised) count(k);
  // Low cells (a rim on the floor, the floor between two close objects) go to the object
  // nearest through low cells: a breadth-first search from every raised cell at once, so a
  // band of low cells between two objects is cut down its middle and never joins them. Only
  // the raised cells beside a low one can place one, so only they seed it (queue_, in
  // index order, as linkRaisedCells found them).
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const std::uint32_t k = queue_[head], root = parent_[k];
    const Candidate& ck = cand_[k];
    if (!ck.raised) count(k);
    for (const std::uint32_t s :
         {slot_[ck.p + 1], slot_[ck.p - 1], slot_[ck.p + pcols], slot_[ck.p - pcols]})
      if (s < kBorder && parent_[s] == kNone) {  // a low cell not yet placed
        parent_[s] = root;
        queue_.push_back(s);
      }
  }
  flush();
  // A part on the low side of a step (a cable guard against a wall) is an object of its own.
  for (const auto& [a, b] : steps_) {
    const std::uint32_t ra = parent_[a], rb = parent_[b];
    if (ra == rb) continue;
    stepped_[above_[a] < above_[b] ? ra : rb] = 1;
  }
  steps_.clear();
}

void ObjectDetection::mergeFringeParts() {
  // The largest part of each group of touching segments.
  principal_.assign(seg_parent_.size(), kNone);
  for (const std::uint32_t k : roots_) {
    std::uint32_t& best = principal_[findRoot(seg_parent_, cand_[k].segment)];
    if (best == kNone || part_cells_[k] > part_cells_[best]) best = k;
  }
  const float min_cells = params_.min_area / cell_area_;
  for (const std::uint32_t k : roots_) {
    if (part_top_[k] >= params_.split_height) continue;
    if (stepped_[k] && part_cells_[k] >= min_cells) continue;  // an object beside a step
    const std::uint32_t best = principal_[findRoot(seg_parent_, cand_[k].segment)];
    if (best != k) parent_[k] = best;
  }
}

}  // namespace predmap
