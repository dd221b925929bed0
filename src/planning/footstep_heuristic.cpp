#include <predmap/planning/footstep_heuristic.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {

namespace {
constexpr float kOctileExcess = 1.0824f;  // the 5-7 metric over Euclidean distance, at worst
// wall_'s bits: a cell under an object of the map that stands for "later", and a rim.
constexpr std::uint8_t kObjectWall = 1, kRimWall = 2;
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
  const std::uint64_t* occupancy = maps.occupancyLayer().data().data();
  for (std::size_t i = 0; i < g.size(); ++i) wall_[i] = (occupancy[i] & bit) != 0 ? kObjectWall : 0;
  // A rim: a known cell more than max_step_height above the lowest known cell of its 3 x 3
  // window. The window's minimum is taken separably: over each row's three cells first
  // (unknown cells count as +inf), then over three rows.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  row_min_.resize(g.size());
  for (int r = 0; r < rows; ++r) {
    const float* z = h.row(r);
    float* m = row_min_.data() + static_cast<std::size_t>(r) * cols;
    const auto known = [&](int c) {
      return c >= 0 && c < cols && std::isfinite(z[c]) ? z[c] : kInf;
    };
    for (int c = 0; c < cols; ++c) m[c] = std::min({known(c - 1), known(c), known(c + 1)});
  }
  for (int r = 0; r < rows; ++r) {
    const float* z = h.row(r);
    const float* m = row_min_.data() + static_cast<std::size_t>(r) * cols;
    const float* up = r > 0 ? m - cols : m;
    const float* down = r + 1 < rows ? m + cols : m;
    std::uint8_t* w = wall_.data() + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c)
      if (std::isfinite(z[c]) && z[c] - std::min({up[c], m[c], down[c]}) > max_step_height)
        w[c] |= kRimWall;
  }
}

// A goal inside the last map's objects (one predicted to come to rest there after the robot
// can have arrived: the goal check let it through) is reached before the object comes, so
// the object cells connected to it are not walls; rims stay walls.
void FootstepHeuristic::openGoalBasin(const Index& goal) {
  const int rows = geometry_.rows(), cols = geometry_.cols();
  const auto at = [&](int r, int c) -> std::uint8_t& {
    return wall_[static_cast<std::size_t>(r) * cols + c];
  };
  if (at(goal.row, goal.col) != kObjectWall) return;
  std::vector<Index> stack{goal};
  at(goal.row, goal.col) = 0;
  while (!stack.empty()) {
    const Index i = stack.back();
    stack.pop_back();
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int r = i.row + dr, c = i.col + dc;
        if (r < 0 || r >= rows || c < 0 || c >= cols || at(r, c) != kObjectWall) continue;
        at(r, c) = 0;
        stack.emplace_back(r, c);
      }
  }
}

void FootstepHeuristic::build(const PredictionMapSet& maps, const RobotPose& goal,
                              float max_step_height, bool predict, float reach, float slack) {
  const GridGeometry& g = maps.geometry();
  geometry_ = g;
  reach_ = reach, slack_ = slack;
  markWalls(maps, max_step_height, predict);
  Index gi = Index::Zero();
  g.index(Position(goal.x, goal.y), gi);
  if (predict) openGoalBasin(gi);
  const int rows = g.rows(), cols = g.cols();
  // Dial's algorithm (a bucket queue) on integer costs 5 (straight) and 7 (diagonal): linear
  // in the cells, where a binary heap took 4 ms for 200 x 200. 7/5 is within 1% of sqrt(2);
  // the metric exceeds the Euclidean distance by at most 7.7%, inside kOctileExcess.
  // It runs on the grid padded by a ring of walls, so that a neighbour needs no bounds test.
  constexpr int kStraight = 5, kDiagonal = 7, kBuckets = kDiagonal + 1;
  constexpr int kUnreached = std::numeric_limits<int>::max();
  const int pc = cols + 2;
  const std::size_t padded = static_cast<std::size_t>(rows + 2) * pc;
  open_.assign(padded, 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      open_[static_cast<std::size_t>(r + 1) * pc + c + 1] =
          !wall_[static_cast<std::size_t>(r) * cols + c];
  dist_.assign(padded, kUnreached);
  const int step[8] = {-1, 1, -pc, pc, -pc - 1, -pc + 1, pc - 1, pc + 1};
  const int cost[8] = {kStraight, kStraight, kStraight, kStraight,
                       kDiagonal, kDiagonal, kDiagonal, kDiagonal};
  std::vector<int> buckets[kBuckets];
  const int gp = (gi.row + 1) * pc + gi.col + 1;
  dist_[gp] = 0;
  buckets[0].push_back(gp);
  std::size_t pending = 1;
  for (int d = 0; pending > 0; ++d) {
    std::vector<int>& bucket = buckets[d % kBuckets];
    for (std::size_t b = 0; b < bucket.size(); ++b) {  // costs >= 5: nothing joins this bucket now
      const int i = bucket[b];
      --pending;
      if (dist_[i] != d) continue;  // a stale entry
      for (int n = 0; n < 8; ++n) {
        const int j = i + step[n];
        const int nd = d + cost[n];
        if (open_[j] && nd < dist_[j]) {
          dist_[j] = nd;
          buckets[nd % kBuckets].push_back(j);
          ++pending;
        }
      }
    }
    bucket.clear();
  }
  metres_.resize(g.size());
  const float unit = g.resolution() / kStraight;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int d = dist_[static_cast<std::size_t>(r + 1) * pc + c + 1];
      metres_[static_cast<std::size_t>(r) * cols + c] =
          d == kUnreached ? std::numeric_limits<float>::infinity() : d * unit;
    }
}

float FootstepHeuristic::steps(const Footstep& f) const {
  Index i = Index::Zero();
  if (!geometry_.index(Position(f.x, f.y), i)) return std::numeric_limits<float>::infinity();
  const float d = metres_[geometry_.offset(i)];
  return std::isinf(d) ? d : std::max(0.f, d / kOctileExcess - slack_) / reach_;
}

}  // namespace predmap
