#include <predmap/common/error.h>
#include <predmap/tracking/object_splitting.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {

void ObjectSplitting::setParameters(const Parameters& p) {
  if (p.min_frames < 1)
    detail::throwInvalid("ObjectSplitting", "min_frames", p.min_frames, "must be >= 1");
  if (p.claim_unseen_frames < 0)
    detail::throwInvalid("ObjectSplitting", "claim_unseen_frames", p.claim_unseen_frames,
                         "must be >= 0");
  if (!(p.min_cover > 0.f && p.min_cover <= 1.f))
    detail::throwInvalid("ObjectSplitting", "min_cover", p.min_cover, "must be in (0, 1]");
  params_ = p;
}

std::size_t ObjectSplitting::split(const GridGeometry& grid, const std::vector<Track>& tracks,
                                   double stamp, float top_tolerance,
                                   std::vector<Object>& objects) {
  if (!(top_tolerance >= 0.f) || !std::isfinite(top_tolerance))
    detail::throwInvalid("ObjectSplitting::split", "top_tolerance", top_tolerance,
                         "must be finite and >= 0");
  if (!params_.enabled || tracks.size() < 2) return 0;
  if (claims_.capacity() < tracks.size()) claims_.reserve(tracks.size() + 8);  // not per cycle
  std::size_t splits = 0;
  const std::size_t n = objects.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Object& o = objects[i];
    if (o.cells.empty()) continue;
    findClaims(o, tracks, stamp, grid.resolution());
    if (claims_.size() < 2 || !assignCells(tracks)) continue;
    shares_.resize(claims_.size());
    std::size_t made = 0;
    for (std::size_t c = 0; c < claims_.size(); ++c) {
      makeShare(grid, o, static_cast<int>(c), top_tolerance, shares_[made]);
      made += !shares_[made].cells.empty();
    }
    objects[i] = shares_[0];
    for (std::size_t s = 1; s < made; ++s) objects.push_back(shares_[s]);
    ++splits;
  }
  return splits;
}

void ObjectSplitting::findClaims(const Object& o, const std::vector<Track>& tracks, double stamp,
                                 float resolution) {
  claims_.clear();
  // Bounding boxes first: most objects have at most one track near them, and then nothing
  // is rasterized.
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const Track& tr = tracks[t];
    if (tr.unseen > params_.claim_unseen_frames ||
        static_cast<int>(tr.history.size()) < params_.min_frames || tr.last.cells.empty())
      continue;
    const Eigen::Vector2f move =
        ObjectTracker::expectedPosition(tr, stamp) - tr.history.back().position;
    if (tr.last.max.x() + move.x() < o.min.x() || tr.last.min.x() + move.x() > o.max.x() ||
        tr.last.max.y() + move.y() < o.min.y() || tr.last.min.y() + move.y() > o.max.y())
      continue;
    claims_.push_back(
        {static_cast<int>(t), Index(static_cast<int>(std::lround(move.y() / resolution)),
                                    static_cast<int>(std::lround(move.x() / resolution)))});
  }
  if (claims_.size() < 2) return;
  // o's bounding box in cells, as a raster of its cells.
  int r0 = o.cell.row, r1 = r0, c0 = o.cell.col, c1 = c0;
  for (const Object::Cell& c : o.cells) {
    r0 = std::min(r0, o.cell.row + c.dr), r1 = std::max(r1, o.cell.row + c.dr);
    c0 = std::min(c0, o.cell.col + c.dc), c1 = std::max(c1, o.cell.col + c.dc);
  }
  box_lo_ = Index(r0, c0);
  box_rows_ = r1 - r0 + 1, box_cols_ = c1 - c0 + 1;
  owner_.assign(static_cast<std::size_t>(box_rows_) * box_cols_, -2);
  for (const Object::Cell& c : o.cells)
    owner_[static_cast<std::size_t>(o.cell.row + c.dr - r0) * box_cols_ +
           (o.cell.col + c.dc - c0)] = -1;
  // Keep the tracks whose predicted footprint the object covers enough of.
  std::size_t kept = 0;
  for (const Claim& claim : claims_) {
    const Track& tr = tracks[static_cast<std::size_t>(claim.track)];
    const Index base = tr.last.cell + claim.shift;
    std::size_t covered = 0;
    for (const Object::Cell& c : tr.last.cells) {
      const int r = base.row + c.dr - r0, col = base.col + c.dc - c0;
      covered += r >= 0 && col >= 0 && r < box_rows_ && col < box_cols_ &&
                 owner_[static_cast<std::size_t>(r) * box_cols_ + col] != -2;
    }
    if (covered >= params_.min_cover * tr.last.cells.size()) claims_[kept++] = claim;
  }
  claims_.resize(kept);
  // Pieces of one object cut by the image border are tracks never seen whole: a split needs
  // a claim by a track seen whole, whose footprint is a whole object of its own.
  const bool any_whole = std::any_of(claims_.begin(), claims_.end(), [&](const Claim& c) {
    return tracks[static_cast<std::size_t>(c.track)].whole_detections >= params_.min_frames;
  });
  if (!any_whole) claims_.clear();
}

bool ObjectSplitting::assignCells(const std::vector<Track>& tracks) {
  // Seeds: the cells of exactly one predicted footprint.
  for (std::size_t k = 0; k < claims_.size(); ++k) {
    const Track& tr = tracks[static_cast<std::size_t>(claims_[k].track)];
    const Index base = tr.last.cell + claims_[k].shift;
    for (const Object::Cell& c : tr.last.cells) {
      const int r = base.row + c.dr - box_lo_.row, col = base.col + c.dc - box_lo_.col;
      if (r < 0 || col < 0 || r >= box_rows_ || col >= box_cols_) continue;
      int& w = owner_[static_cast<std::size_t>(r) * box_cols_ + col];
      if (w == -1)
        w = static_cast<int>(k);
      else if (w >= 0 && w != static_cast<int>(k))
        w = -3;
    }
  }
  // The rest to the nearest seed through the object.
  queue_.clear();
  for (std::size_t i = 0; i < owner_.size(); ++i)
    if (owner_[i] >= 0) queue_.push_back(static_cast<int>(i));
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const int i = queue_[head], r = i / box_cols_, c = i % box_cols_;
    for (const int j : {c + 1 < box_cols_ ? i + 1 : -1, c > 0 ? i - 1 : -1,
                        r + 1 < box_rows_ ? i + box_cols_ : -1, r > 0 ? i - box_cols_ : -1})
      if (j >= 0 && (owner_[j] == -1 || owner_[j] == -3)) {
        owner_[j] = owner_[i];
        queue_.push_back(j);
      }
  }
  count_.assign(claims_.size(), 0);
  for (const int w : owner_)
    if (w >= 0) ++count_[static_cast<std::size_t>(w)];
  const auto& count = count_;
  const int largest =
      static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  for (int& w : owner_)
    if (w == -1 || w == -3)
      w = largest;  // not connected to any footprint (cannot happen for a connected object)
  return std::count_if(count.begin(), count.end(), [](std::size_t c) { return c > 0; }) >= 2;
}

void ObjectSplitting::makeShare(const GridGeometry& grid, const Object& o, int c,
                                float top_tolerance, Object& out) const {
  out.cells.clear();
  out.segments = o.segments;
  out.stamp = o.stamp;
  float top = -INFINITY, share_top = -INFINITY;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Index lo(std::numeric_limits<int>::max(), std::numeric_limits<int>::max()), hi(-1, -1);
  for (const Object::Cell& cell : o.cells) {
    top = std::max(top, cell.h);
    const Index at(o.cell.row + cell.dr, o.cell.col + cell.dc);
    if (owner_[static_cast<std::size_t>(at.row - box_lo_.row) * box_cols_ +
               (at.col - box_lo_.col)] != c)
      continue;
    const Position p = grid.cellCentre(at);
    sum += Eigen::Vector3d(p.x(), p.y(), cell.h);
    share_top = std::max(share_top, cell.h);
    lo = lo.min(at), hi = hi.max(at);
    out.cells.push_back({at.row, at.col, cell.h});  // absolute for now
  }
  if (out.cells.empty()) return;
  const std::size_t count = out.cells.size();
  out.area = count * grid.resolution() * grid.resolution();
  out.centroid = (sum / static_cast<double>(count)).cast<float>();
  out.height = o.height - (top - share_top);  // the same support below both shares
  out.min = grid.cellCentre(lo);
  out.max = grid.cellCentre(hi);
  Index ci;
  if (!grid.index(out.centroid.head<2>(), ci)) ci = (lo + hi) / 2;
  out.cell = ci;
  for (Object::Cell& cell : out.cells) cell.dr -= ci.row, cell.dc -= ci.col;
  describeTop(grid, top_tolerance, out);
}

}  // namespace predmap
