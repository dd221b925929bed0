#include <predmap/common/error.h>
#include <predmap/tracking/object_tracker.h>

#include <flann/flann.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

namespace predmap {

ObjectTracker::ObjectTracker(const Parameters& p, const MotionPredictor::Parameters& m)
    : predictor_(m) {
  setParameters(p);
}

void ObjectTracker::setParameters(const Parameters& p) {
  if (!(p.score_scale > 0.0) || !std::isfinite(p.score_scale))
    detail::throwInvalid("ObjectTracker", "score_scale", p.score_scale, "must be > 0");
  if (!(p.score_falloff > 0.0) || !std::isfinite(p.score_falloff))
    detail::throwInvalid("ObjectTracker", "score_falloff", p.score_falloff, "must be > 0");
  if (!(p.min_score >= 0.0 && p.min_score < p.score_scale))
    detail::throwInvalid("ObjectTracker", "min_score", p.min_score, "must be in [0, a)");
  if (p.full_rate_samples < 1)
    detail::throwInvalid("ObjectTracker", "full_rate_samples", p.full_rate_samples, "must be >= 1");
  if (!(p.history_seconds >= 0.0) || !std::isfinite(p.history_seconds))
    detail::throwInvalid("ObjectTracker", "history_seconds", p.history_seconds,
                         "must be finite and >= 0");
  if (!(p.history_spacing > 0.0) || !std::isfinite(p.history_spacing))
    detail::throwInvalid("ObjectTracker", "history_spacing", p.history_spacing,
                         "must be finite and > 0");
  if (!std::isfinite(p.passive_max_height))
    detail::throwInvalid("ObjectTracker", "passive_max_height", p.passive_max_height,
                         "must be finite");
  if (!(p.flat_top_share >= 0.f && p.flat_top_share <= 1.f))
    detail::throwInvalid("ObjectTracker", "flat_top_share", p.flat_top_share, "must be in [0, 1]");
  if (!(p.view_bias_scale >= 0.f) || !std::isfinite(p.view_bias_scale))
    detail::throwInvalid("ObjectTracker", "view_bias_scale", p.view_bias_scale,
                         "must be finite and >= 0");
  if (p.whole_samples < 1)
    detail::throwInvalid("ObjectTracker", "whole_samples", p.whole_samples, "must be >= 1");
  if (p.keep_unseen_frames < 0)
    detail::throwInvalid("ObjectTracker", "keep_unseen_frames", p.keep_unseen_frames,
                         "must be >= 0");
  if (p.gating_min_pairs < 0)
    detail::throwInvalid("ObjectTracker", "gating_min_pairs", p.gating_min_pairs, "must be >= 0");
  if (!(p.gate_interval > 0.0) || !std::isfinite(p.gate_interval))
    detail::throwInvalid("ObjectTracker", "gate_interval", p.gate_interval,
                         "must be finite and > 0");
  params_ = p;
  whole_.reserve(historyCapacity());  // allocated once: fitSamples copies into it
  view_.reserve(historyCapacity());
}

void ObjectTracker::moveGrid(const Index& by) {
  for (Track& t : tracks_) t.last.cell = t.last.cell - by;
}

void ObjectTracker::reset() {
  tracks_.clear();
  object_track_.clear();
  next_id_ = 1;
  last_stamp_ = -std::numeric_limits<double>::infinity();
}

void ObjectTracker::assignDense(const std::vector<Object>& objects) {
  const int n = static_cast<int>(objects.size()), m = static_cast<int>(tracks_.size());
  cost_.resize(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const float r2 = (points_[i] - expected_[j]).squaredNorm();
      cost_(i, j) = params_.score_scale - params_.score_scale * std::exp(-k_[j] * r2);
    }
  solver_.solve(cost_, 0.5 * (params_.score_scale - params_.min_score), result_);
  row_to_col_ = result_.row_to_col;
}

namespace {
int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}
}  // namespace

void ObjectTracker::assignGated(const std::vector<Object>& objects) {
  const int n = static_cast<int>(objects.size()), m = static_cast<int>(tracks_.size());
  row_to_col_.assign(n, -1);
  // Candidate pairs: within the radius where S = a exp(-k r^2) falls to min_score (the
  // widest gate for the search, each track's own for the pairs).
  const double gate = params_.min_score > 0.0 ? std::log(params_.score_scale / params_.min_score)
                                              : std::numeric_limits<double>::infinity();
  const double r2 = gate / *std::min_element(k_.begin(), k_.end());
  std::vector<float> tracks_xy(2 * static_cast<std::size_t>(m)),
      objects_xy(2 * static_cast<std::size_t>(n));
  for (int j = 0; j < m; ++j) {
    tracks_xy[2 * j] = expected_[j].x();
    tracks_xy[2 * j + 1] = expected_[j].y();
  }
  for (int i = 0; i < n; ++i) {
    objects_xy[2 * i] = points_[i].x();
    objects_xy[2 * i + 1] = points_[i].y();
  }
  flann::Index<flann::L2_Simple<float>> index(flann::Matrix<float>(tracks_xy.data(), m, 2),
                                              flann::KDTreeSingleIndexParams(10));
  index.buildIndex();
  std::vector<std::vector<std::size_t>> found;
  std::vector<std::vector<float>> dist;
  index.radiusSearch(flann::Matrix<float>(objects_xy.data(), n, 2), found, dist,
                     static_cast<float>(std::min(r2, 1e30)), flann::SearchParams(-1));
  // Groups of objects and tracks linked by candidate pairs are independent problems.
  std::vector<int> parent(n + m);
  std::iota(parent.begin(), parent.end(), 0);
  for (int i = 0; i < n; ++i)
    for (const std::size_t j : found[i])
      parent[findRoot(parent, i)] = findRoot(parent, n + static_cast<int>(j));
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> groups;  // root -> (objects, tracks)
  for (int i = 0; i < n; ++i)
    if (!found[i].empty()) groups[findRoot(parent, i)].first.push_back(i);
  for (int j = 0; j < m; ++j) {
    auto it = groups.find(findRoot(parent, n + j));
    if (it != groups.end()) it->second.second.push_back(j);
  }
  for (const auto& [root, members] : groups) {
    const auto& rows = members.first;
    const auto& cols = members.second;
    // Pairs outside the gate cost a, which is more than leaving both unassigned.
    cost_.setConstant(static_cast<int>(rows.size()), static_cast<int>(cols.size()),
                      params_.score_scale);
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const float d2 = (points_[rows[r]] - expected_[cols[c]]).squaredNorm();
        const double k = k_[cols[c]];
        if (d2 <= gate / k)
          cost_(r, c) = params_.score_scale - params_.score_scale * std::exp(-k * d2);
      }
    solver_.solve(cost_, 0.5 * (params_.score_scale - params_.min_score), result_);
    for (std::size_t r = 0; r < rows.size(); ++r)
      if (result_.row_to_col[r] >= 0) row_to_col_[rows[r]] = cols[result_.row_to_col[r]];
  }
}

void ObjectTracker::classify(Track& t, const Object& o) const {
  t.max_height = std::max(t.max_height, o.height);
  ++t.detections;
  t.flat_detections += o.top_share >= params_.flat_top_share;
  t.whole_detections += !o.at_view_edge;
  if (t.max_height > params_.passive_max_height)
    t.motion_class = MotionClass::Free;
  else
    t.motion_class =
        2 * t.flat_detections >= t.detections ? MotionClass::Sliding : MotionClass::Rolling;
  // A running mean of the squared distance over the first full_rate_samples detections, then an
  // exponential one with the same memory. An object without a top (top_share 0) says nothing.
  if (o.top_share > 0.f) {
    const float d2 = (o.top_centre - o.centroid.head<2>()).squaredNorm();
    const float w = 1.f / static_cast<float>(std::min(t.detections, params_.full_rate_samples));
    t.view_bias = std::sqrt(t.view_bias * t.view_bias + w * (d2 - t.view_bias * t.view_bias));
  }
}

std::size_t ObjectTracker::historyCapacity() const {
  return static_cast<std::size_t>(params_.full_rate_samples) +
         static_cast<std::size_t>(std::ceil(params_.history_seconds / params_.history_spacing)) + 2;
}

void ObjectTracker::appendSample(TrackHistory& h, const TrackSample& sample) const {
  h.push_back(sample);
  // The sample that just left the full-rate part stays only if history_spacing after the
  // older one before it; the oldest go once history_seconds old. The history's size is
  // then bounded by historyCapacity().
  const std::ptrdiff_t leaving =
      static_cast<std::ptrdiff_t>(h.size()) - params_.full_rate_samples - 1;
  if (leaving >= 1 && h[leaving].stamp - h[leaving - 1].stamp < params_.history_spacing - 1e-9)
    h.erase(h.begin() + leaving);
  std::size_t old = 0;
  while (old + static_cast<std::size_t>(params_.full_rate_samples) < h.size() &&
         sample.stamp - h[old].stamp > params_.history_seconds + 1e-9)
    ++old;
  h.erase(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(old));
}

static_assert(std::tuple_size<decltype(TrackSample::far_reach)>::value ==
                  static_cast<std::size_t>(Object::kReachDirections),
              "a sample keeps each of an object's far reaches");

std::size_t ObjectTracker::viewExplains(const TrackHistory& h, std::size_t a, std::size_t b) const {
  constexpr std::size_t kNo = std::numeric_limits<std::size_t>::max();
  const MotionPredictor::Parameters& mp = predictor_.getParameters();
  std::size_t first = b;  // the run's samples within the predictor's window
  while (first > a && h[b].stamp - h[first - 1].stamp <= mp.window + 1e-9) --first;
  // A short run is left as it is: its centroid has not drifted far, and over a short span
  // the reaches' noise hides a slow motion (0.3 s: a box cut while a head turns at 75
  // degrees a second is dynamic within half a second).
  if (h[b].stamp - h[first].stamp < 0.3 * mp.window) return kNo;
  // What may change over a span: as much as the static test lets a track move (static_distance
  // either side of its mean over the window), and one static_distance more for the cells'
  // noise (a reach is a cell centre's).
  const auto allowed = [&](double span) {
    return static_cast<float>(mp.static_distance * (2.0 * std::min(1.0, span / mp.window) + 1.0));
  };
  // Each direction is judged over the samples it faces away from the cut in (a turning
  // head turns the cut, and with it the directions).
  constexpr int kDirections = Object::kReachDirections;
  std::array<int, 64> judged{};  // per sample of the window: the judged directions it is in
  if (b + 1 - first > judged.size()) first = b + 1 - judged.size();  // (a window at 64 fps)
  for (int d = 0; d < kDirections; ++d) {
    float lo = INFINITY, hi = -INFINITY;
    double t0 = INFINITY, t1 = -INFINITY;
    int samples = 0;
    for (std::size_t k = first; k <= b; ++k) {
      const float reach = h[k].far_reach[static_cast<std::size_t>(d)];
      if (std::isnan(reach)) continue;
      lo = std::min(lo, reach), hi = std::max(hi, reach);
      t0 = std::min(t0, h[k].stamp), t1 = std::max(t1, h[k].stamp);
      ++samples;
    }
    if (samples < 2) continue;
    if (hi - lo > allowed(t1 - t0)) return kNo;
    for (std::size_t k = first; k <= b; ++k)
      judged[k - first] += !std::isnan(h[k].far_reach[static_cast<std::size_t>(d)]);
  }
  // Every sample in two judged directions at least, so that a motion along the border shows
  // in one of them (at sin 22.5-40 degrees of its speed: the view itself moves the centroid
  // along a turning border too, so the centroid cannot tell).
  // And the view moved in most of them: a still camera's border reveals nothing, and the
  // reaches would only hide a slow motion.
  std::size_t moved = 0;
  for (std::size_t k = first; k <= b; ++k) {
    if (judged[k - first] < 2) return kNo;
    moved += h[k].view_moved;
  }
  return 2 * moved >= b + 1 - first ? first : kNo;
}

bool ObjectTracker::placeViewMotion(const TrackHistory& h) {
  bool any = false;
  for (std::size_t a = 0; a < h.size();) {
    if (!h[a].partial) {
      ++a;
      continue;
    }
    std::size_t b = a;  // [a, b]: a run of partial samples, whole ones (if any) around it
    while (b + 1 < h.size() && h[b + 1].partial) ++b;
    const std::size_t first = viewExplains(h, a, b);
    if (first <= b) {
      if (!any) view_.assign(h.begin(), h.end());
      any = true;
      // It stood still over [first, b]: where the whole sample after the run saw it (one
      // that came into view), else where the run saw it last. (Not at a whole sample
      // before it: the object may have moved on a little, within the test's noise, since.)
      const Eigen::Vector2f at = b + 1 < h.size() ? h[b + 1].position : h[b].position;
      for (std::size_t k = first; k <= b; ++k) view_[k].position = at;
    }
    a = b + 1;
  }
  return any;
}

const TrackHistory& ObjectTracker::fitSamples(const TrackHistory& history,
                                              const TrackHistory*& refit) {
  const TrackHistory& h = placeViewMotion(history) ? view_ : history;
  refit = &h;
  // The partly seen samples before the latest whole one go (an object that came into view);
  // those after it stay (one leaving the view: its model must follow the detections that
  // association compares it with, or the track is lost at the border).
  std::size_t last_whole = h.size(), whole = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    if (!h[i].partial) ++whole, last_whole = i;
  // Every whole sample lies at or before last_whole: the rest of those are partial.
  const std::size_t dropped = last_whole < h.size() ? last_whole + 1 - whole : 0;
  if (dropped == 0 || whole < static_cast<std::size_t>(params_.whole_samples)) return h;
  whole_.clear();
  for (std::size_t i = 0; i < h.size(); ++i)
    if (!h[i].partial || i > last_whole) whole_.push_back(h[i]);
  return whole_;
}

void ObjectTracker::update(const std::vector<Object>& objects, double stamp) {
  if (!std::isfinite(stamp) || !(stamp > last_stamp_)) {
    std::ostringstream s;
    s << "ObjectTracker::update: frame rejected: stamp " << stamp
      << " s is not after the previous frame's " << last_stamp_ << " s";
    throw Error(s.str());
  }
  const double interval = std::isfinite(last_stamp_) ? stamp - last_stamp_ : params_.gate_interval;
  last_stamp_ = stamp;
  const int n = static_cast<int>(objects.size()), m = static_cast<int>(tracks_.size());
  // Each track is looked for where its motion model puts it at this stamp (the last
  // position for a static or new track): a fast object, a low frame rate or a dropped frame
  // then stays within the gate.
  expected_.resize(static_cast<std::size_t>(m));
  k_.resize(static_cast<std::size_t>(m));
  const double stretch = std::max(1.0, interval / params_.gate_interval);
  for (int j = 0; j < m; ++j) {
    const Track& t = tracks_[static_cast<std::size_t>(j)];
    expected_[static_cast<std::size_t>(j)] = expectedPosition(t, stamp);
    k_[static_cast<std::size_t>(j)] =
        t.model.dynamic() ? params_.score_falloff : params_.score_falloff / (stretch * stretch);
  }
  points_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    points_[static_cast<std::size_t>(i)] = objects[i].trackedPoint(params_.flat_top_share);
  if (static_cast<long>(n) * m > params_.gating_min_pairs)
    assignGated(objects);
  else
    assignDense(objects);
  std::vector<char>& seen = seen_;  // member scratch: a cycle does not allocate
  seen.assign(m, 0);
  object_track_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    int j = row_to_col_[i];
    if (j < 0) {  // a new object
      Track t;
      t.id = next_id_++;
      t.history.reserve(historyCapacity());  // the full size, allocated once
      tracks_.push_back(std::move(t));
      seen.push_back(0);
      j = static_cast<int>(tracks_.size()) - 1;
    }
    Track& t = tracks_[j];
    seen[j] = 1;
    // Headroom for the cells and the segment ids, so that an object whose outline grows by
    // a few cells, or that gains a segment, from frame to frame does not reallocate every time.
    if (t.last.cells.capacity() < objects[i].cells.size())
      t.last.cells.reserve(objects[i].cells.size() * 3 / 2);
    if (t.last.segments.capacity() < objects[i].segments.size())
      t.last.segments.reserve(objects[i].segments.size() + 8);
    t.last = objects[i];
    t.unseen = 0;
    classify(t, objects[i]);
    appendSample(t.history, {stamp, points_[i], objects[i].at_view_edge, objects[i].far_reach,
                             objects[i].view_moved});
    const TrackHistory* refit = nullptr;
    const TrackHistory& samples = fitSamples(t.history, refit);
    predictor_.fit(samples, t.model, t.motion_class);
    // The whole samples may correct a moving track's motion, but never stop it: a few of
    // them at the end of a slide look static while the partly seen ones before moved (and a
    // static track's cells go into the global map).
    if (&samples != refit && !t.model.dynamic()) predictor_.fit(*refit, t.model, t.motion_class);
    t.model.view_sigma = params_.view_bias_scale * t.view_bias;
    object_track_[i] = j;
  }
  // Tracks not seen this frame age; old ones end. Indices into tracks_ shift, so the
  // object-to-track map is rebuilt.
  // Compacted in place, so that the surviving tracks keep their storage.
  std::vector<int>& new_index = new_index_;
  new_index.assign(tracks_.size(), -1);
  std::size_t kept = 0;
  for (std::size_t j = 0; j < tracks_.size(); ++j) {
    if (!seen[j] && ++tracks_[j].unseen > params_.keep_unseen_frames) continue;
    new_index[j] = static_cast<int>(kept);
    if (kept != j) tracks_[kept] = std::move(tracks_[j]);
    ++kept;
  }
  tracks_.resize(kept);
  for (int& j : object_track_) j = new_index[j];
}

}  // namespace predmap
