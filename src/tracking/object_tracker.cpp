#include <predmap/common/error.h>
#include <predmap/tracking/object_tracker.h>

#include <cmath>
#include <sstream>

namespace predmap {

ObjectTracker::ObjectTracker(const Parameters& p, const MotionPredictor::Parameters& m) : predictor_(m) {
  setParameters(p);
}

void ObjectTracker::setParameters(const Parameters& p) {
  if (!(p.a > 0.0) || !std::isfinite(p.a)) detail::throwInvalid("ObjectTracker", "a", p.a, "must be > 0");
  if (!(p.k > 0.0) || !std::isfinite(p.k)) detail::throwInvalid("ObjectTracker", "k", p.k, "must be > 0");
  if (!(p.min_score >= 0.0 && p.min_score < p.a))
    detail::throwInvalid("ObjectTracker", "min_score", p.min_score, "must be in [0, a)");
  if (p.f_max < 1) detail::throwInvalid("ObjectTracker", "f_max", p.f_max, "must be >= 1");
  if (p.max_unseen < 0) detail::throwInvalid("ObjectTracker", "max_unseen", p.max_unseen, "must be >= 0");
  params_ = p;
}

void ObjectTracker::reset() {
  tracks_.clear();
  object_track_.clear();
  next_id_ = 1;
  last_stamp_ = -std::numeric_limits<double>::infinity();
}

void ObjectTracker::update(const std::vector<Object>& objects, double stamp) {
  if (!std::isfinite(stamp) || !(stamp > last_stamp_)) {
    std::ostringstream s;
    s << "ObjectTracker::update: frame rejected: stamp " << stamp << " s is not after the previous frame's "
      << last_stamp_ << " s";
    throw Error(s.str());
  }
  last_stamp_ = stamp;
  const int n = static_cast<int>(objects.size()), m = static_cast<int>(tracks_.size());
  cost_.resize(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const float r2 = (objects[i].centroid.head<2>() - tracks_[j].last.centroid.head<2>()).squaredNorm();
      cost_(i, j) = params_.a - params_.a * std::exp(-params_.k * r2);
    }
  solver_.solve(cost_, 0.5 * (params_.a - params_.min_score), result_);
  std::vector<char> seen(m, 0);
  object_track_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    int j = result_.row_to_col[i];
    if (j < 0) {  // a new object
      Track t;
      t.id = next_id_++;
      tracks_.push_back(std::move(t));
      seen.push_back(0);
      j = static_cast<int>(tracks_.size()) - 1;
    }
    Track& t = tracks_[j];
    seen[j] = 1;
    t.last = objects[i];
    t.unseen = 0;
    t.history.push_back({stamp, objects[i].centroid.head<2>()});
    if (static_cast<int>(t.history.size()) > params_.f_max) t.history.erase(t.history.begin());
    predictor_.fit(t.history, t.model);
    object_track_[i] = j;
  }
  // Tracks not seen this frame age; old ones end. Indices into tracks_ shift, so the
  // object-to-track map is rebuilt.
  std::vector<int> new_index(tracks_.size(), -1);
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (std::size_t j = 0; j < tracks_.size(); ++j) {
    if (!seen[j] && ++tracks_[j].unseen > params_.max_unseen) continue;
    new_index[j] = static_cast<int>(kept.size());
    kept.push_back(std::move(tracks_[j]));
  }
  tracks_ = std::move(kept);
  for (int& j : object_track_) j = new_index[j];
}

}  // namespace predmap
