#pragma once
// Scores tracking against the simulator's truth, the same way on both paths (true top views
// and rendered camera clouds): per frame, every object that is visible in at least
// min_cells grid cells is a ground-truth object; a detection belongs to the object that
// holds the majority of its cells in the true top view (labels dilated by one cell, since
// the median filter and the object rim reach one cell beyond the top); MOTA = 1 - (misses
// + false positives + identity switches) / ground-truth objects.
//
// Matching by cells rather than by centroid distance keeps the score fair on the camera
// path, where an object entering the image or half hidden behind another is detected
// from its visible part only, with its centroid far from the true one.
//
// A detection on an object that is not visible this frame (out of view, or hidden) comes
// from the map's memory (the online global map keeps the static scene): it is no false
// positive, since the object is there, nor a hit, since nothing was seen; it is counted
// apart (unseen), as MOT benchmarks ignore detections matched to ground truth they do not
// score.
#include <predmap/grid/grid_layer.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_tracker.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>
#include <vector>

namespace predmap_eval {

struct TrackingScore {
  int gt = 0, misses = 0, false_positives = 0, switches = 0;
  int unseen = 0;  ///< detections on an object not visible this frame (from the map's memory)
  /// Found objects that never move (TrackingScorer::setStill), and those of them whose track
  /// was moving (a dynamic motion model: its prediction sweeps the map), counted per frame.
  int still = 0, still_moving = 0;
  double mota() const { return gt ? 1.0 - double(misses + false_positives + switches) / gt : 1.0; }
  TrackingScore& operator+=(const TrackingScore& o) {
    gt += o.gt, misses += o.misses, false_positives += o.false_positives, switches += o.switches;
    unseen += o.unseen;
    still += o.still, still_moving += o.still_moving;
    return *this;
  }
};

class TrackingScorer {
public:
  /// verbose: every miss, false positive and switch is printed to stderr.
  explicit TrackingScorer(int min_cells = 20, bool verbose = false)
      : min_cells_(min_cells), verbose_(verbose) {}

  /// One frame: truth = the true top view's labels (0 floor, i + 1 object i); visible_cells[i]
  /// = grid cells in which object i is seen (on the top-view path: its labelled cells).
  void frame(const predmap::LabelGrid& truth, const std::vector<int>& visible_cells,
             const std::vector<predmap::Object>& objects, const predmap::ObjectTracker& tracker) {
    std::vector<int> ids(objects.size());
    std::vector<char> moving(objects.size());
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const predmap::Track& t = tracker.tracks()[tracker.objectTracks()[k]];
      ids[k] = t.id;
      moving[k] = t.model.dynamic();
    }
    frame(truth, visible_cells, objects, ids, &moving);
  }
  /// Object i never moves when still[i] (the scene's static primitives).
  void setStill(std::vector<char> still) { still_ = std::move(still); }
  /// The same with the track id of each object given (ids[k] for objects[k]): a subset of
  /// a frame's objects can be scored; moving[k]: whether objects[k]'s track moves.
  void frame(const predmap::LabelGrid& truth, const std::vector<int>& visible_cells,
             const std::vector<predmap::Object>& objects, const std::vector<int>& ids,
             const std::vector<char>* moving = nullptr) {
    std::vector<int> owner(objects.size(), 0);
    std::vector<std::pair<int, int>> best_vote(objects.size());
    for (std::size_t k = 0; k < objects.size(); ++k)
      owner[k] = majorityLabel(truth, objects[k], best_vote[k]);
    std::vector<char> scored(visible_cells.size() + 1, 0);  // per label: a ground-truth object
    for (std::size_t i = 0; i < visible_cells.size(); ++i) {
      if (visible_cells[i] < min_cells_) continue;
      scored[i + 1] = 1;
      const int label = static_cast<int>(i) + 1;
      ++score_.gt;
      int best = -1;
      for (std::size_t k = 0; k < objects.size(); ++k)
        if (owner[k] == label && (best < 0 || objects[k].cells.size() > objects[best].cells.size()))
          best = static_cast<int>(k);
      if (best < 0) {
        if (verbose_)
          std::fprintf(stderr, "  miss: object %d (%d cells visible)\n", label - 1,
                       visible_cells[i]);
        ++score_.misses;
        continue;
      }
      owner[best] = -1;  // used: a second detection of the same object is a false positive
      const int id = ids[best];
      countStill(i, objects[best], id, moving && (*moving)[best], moving != nullptr, "");
      auto it = last_id_.find(label);
      if (it != last_id_.end() && it->second != id) {
        ++score_.switches;
        if (verbose_)
          std::fprintf(stderr, "  switch: object %d from track %d to %d\n", label - 1, it->second,
                       id);
      }
      last_id_[label] = id;
    }
    for (std::size_t k = 0; k < objects.size(); ++k) {
      if (owner[k] == -1) continue;
      if (owner[k] > 0 && static_cast<std::size_t>(owner[k]) < scored.size() && !scored[owner[k]]) {
        ++score_.unseen;  // on an object out of sight: the map remembers it
        const std::size_t i = static_cast<std::size_t>(owner[k]) - 1;
        countStill(i, objects[k], ids[k], moving && (*moving)[k], moving != nullptr, ", unseen");
        continue;
      }
      ++score_.false_positives;
      if (verbose_)
        std::fprintf(stderr,
                     "  false positive: %zu cells at (%.2f, %.2f), %.3f m tall, %s (most on "
                     "object %d: %d cells)\n",
                     objects[k].cells.size(), objects[k].centroid.x(), objects[k].centroid.y(),
                     objects[k].height,
                     owner[k] ? "a second detection of one object" : "on no object",
                     best_vote[k].first - 1, best_vote[k].second);
      if (verbose_ && std::getenv("PREDMAP_EVAL_MAPS")) drawFalsePositive(truth, objects[k]);
    }
  }

  const TrackingScore& score() const { return score_; }

private:
  // A found object i that never moves, and whether its track moves (known: whether moving
  // was given at all).
  void countStill(std::size_t i, const predmap::Object& o, int id, bool track_moves, bool known,
                  const char* note) {
    if (!known || i >= still_.size() || !still_[i]) return;
    ++score_.still;
    if (!track_moves) return;
    ++score_.still_moving;
    if (verbose_)
      std::fprintf(stderr, "  still object %zu moving (track %d, %zu cells%s%s)\n", i, id,
                   o.cells.size(), o.at_view_edge ? ", cut" : "", note);
  }

  // The object label that holds more than half of the detection's cells (a cell counts
  // for a label when the label is at the cell or a 4-neighbour); 0 when none does. best:
  // the label with the most votes and its votes (0, 0 when no cell is on an object).
  static int majorityLabel(const predmap::LabelGrid& truth, const predmap::Object& o,
                           std::pair<int, int>& best) {
    std::map<std::uint32_t, int> votes;
    const auto& L = truth.data();
    for (const auto& c : o.cells) {
      const int r = o.cell.row + c.dr, col = o.cell.col + c.dc;
      std::uint32_t seen[5];
      int n = 0;
      const int dr[5] = {0, 1, -1, 0, 0}, dc[5] = {0, 0, 0, 1, -1};
      for (int k = 0; k < 5; ++k) {
        const int rr = r + dr[k], cc = col + dc[k];
        if (rr < 0 || cc < 0 || rr >= L.rows() || cc >= L.cols() || !L(rr, cc)) continue;
        bool dup = false;
        for (int j = 0; j < n; ++j) dup |= seen[j] == L(rr, cc);
        if (!dup) seen[n++] = L(rr, cc);
      }
      for (int j = 0; j < n; ++j) ++votes[seen[j]];
    }
    best = {0, 0};
    for (const auto& [label, count] : votes)
      if (count > best.second) best = {static_cast<int>(label), count};
    return 2 * best.second > static_cast<int>(o.cells.size()) ? best.first : 0;
  }

  // With PREDMAP_EVAL_MAPS set, a false positive's cells and the truth around them, one
  // character a cell, +y up: '#' the detection on the floor, a digit the detection on an
  // object (its label, the object's index + 1, mod 10), a letter an object's cell outside
  // the detection ('a' + label mod 10), '.' the floor. Row numbers on the left.
  static void drawFalsePositive(const predmap::LabelGrid& truth, const predmap::Object& o) {
    const auto& L = truth.data();
    std::vector<char> det(L.size(), 0);
    int r0 = 1 << 30, r1 = -1, c0 = 1 << 30, c1 = -1;
    for (const auto& c : o.cells) {
      const int r = o.cell.row + c.dr, col = o.cell.col + c.dc;
      det[r * L.cols() + col] = 1;
      r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, col), c1 = std::max(c1, col);
    }
    for (int r = std::min(static_cast<int>(L.rows()) - 1, r1 + 6); r >= std::max(0, r0 - 6); --r) {
      std::fprintf(stderr, "   %3d ", r);
      for (int c = std::max(0, c0 - 6); c <= std::min(static_cast<int>(L.cols()) - 1, c1 + 6);
           ++c) {
        const bool d = det[r * L.cols() + c];
        const unsigned l = L(r, c);
        std::fputc(d ? (l ? '0' + l % 10 : '#') : (l ? 'a' + l % 10 : '.'), stderr);
      }
      std::fputc('\n', stderr);
    }
  }

  int min_cells_;
  bool verbose_;
  TrackingScore score_;
  std::vector<char> still_;
  std::map<int, int> last_id_;  // ground-truth label -> last track id
};

}  // namespace predmap_eval
