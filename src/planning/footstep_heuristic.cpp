#include <predmap/planning/footstep_heuristic.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {

namespace {
constexpr float kOctileExcess = 1.0824f;  // the 5-7 metric over Euclidean distance, at worst
}  // namespace

void FootstepHeuristic::markWalls(const PredictionMapSet& maps, float max_step_height,
                                  bool predict) {
  const GridGeometry& g = maps.geometry();
  const int rows = g.rows(), cols = g.cols();
  const HeightGrid& h = maps.baseHeights();
  wall_.assign(g.size(), 0);
  // In static mode the current map's dynamic objects are as permanent as walls to the
  // search, so the heuristic treats them so (no basin of states in front of them).
  // In prediction mode, so are the objects of the last map (those predicted to come to
  // rest, like a ball stopping in a gap): a step taken late meets them where they rest. The
  // heuristic then guides the search around them (an early passage is still found, at the
  // price of more expansions).
  const std::uint64_t bit = predict ? std::uint64_t{1} << (maps.mapCount() - 1) : 1u;
  for (std::size_t i = 0; i < g.size(); ++i)
    wall_[i] =
        (maps.occupancy(Index(static_cast<int>(i) / cols, static_cast<int>(i) % cols)) & bit) != 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float z = h(r, c);
      if (!std::isfinite(z)) continue;
      float lowest = z;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr >= 0 && rr < rows && cc >= 0 && cc < cols && std::isfinite(h(rr, cc)))
            lowest = std::min(lowest, h(rr, cc));
        }
      wall_[g.offset(Index(r, c))] |= z - lowest > max_step_height;
    }
}

void FootstepHeuristic::build(const PredictionMapSet& maps, const RobotPose& goal,
                              float max_step_height, bool predict, float reach, float slack) {
  const GridGeometry& g = maps.geometry();
  geometry_ = g;
  reach_ = reach, slack_ = slack;
  markWalls(maps, max_step_height, predict);
  const int rows = g.rows(), cols = g.cols();
  // Dial's algorithm (a bucket queue) on integer costs 5 (straight) and 7 (diagonal): linear
  // in the cells, where a binary heap took 4 ms for 200 x 200. 7/5 is within 1% of sqrt(2);
  // the metric exceeds the Euclidean distance by at most 7.7%, inside kOctileExcess.
  constexpr int kStraight = 5, kDiagonal = 7, kBuckets = kDiagonal + 1;
  std::vector<int> dist(g.size(), std::numeric_limits<int>::max());
  std::vector<int> buckets[kBuckets];
  Index gi = Index::Zero();
  g.index(Position(goal.x, goal.y), gi);
  dist[g.offset(gi)] = 0;
  buckets[0].push_back(static_cast<int>(g.offset(gi)));
  std::size_t pending = 1;
  for (int d = 0; pending > 0; ++d) {
    std::vector<int>& bucket = buckets[d % kBuckets];
    for (std::size_t b = 0; b < bucket.size(); ++b) {  // costs >= 5: nothing joins this bucket now
      const int i = bucket[b];
      --pending;
      if (dist[i] != d) continue;  // a stale entry
      const int r = i / cols, c = i % cols;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
          const int j = rr * cols + cc;
          if (wall_[j]) continue;
          const int nd = d + (dr != 0 && dc != 0 ? kDiagonal : kStraight);
          if (nd < dist[j]) {
            dist[j] = nd;
            buckets[nd % kBuckets].push_back(j);
            ++pending;
          }
        }
    }
    bucket.clear();
  }
  metres_.resize(g.size());
  const float unit = g.resolution() / kStraight;
  for (std::size_t i = 0; i < g.size(); ++i)
    metres_[i] = dist[i] == std::numeric_limits<int>::max() ? std::numeric_limits<float>::infinity()
                                                            : dist[i] * unit;
}

float FootstepHeuristic::steps(const Footstep& f) const {
  Index i = Index::Zero();
  if (!geometry_.index(Position(f.x, f.y), i)) return std::numeric_limits<float>::infinity();
  const float d = metres_[geometry_.offset(i)];
  return std::isinf(d) ? d : std::max(0.f, d / kOctileExcess - slack_) / reach_;
}

}  // namespace predmap
