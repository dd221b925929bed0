#pragma once
/// \file object_splitting.h
/// \brief ObjectSplitting: one detected object that covers the predicted footprints of two
/// or more tracks is split between them, so that objects that touch keep their ids.

#include <predmap/grid/grid_geometry.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_tracker.h>

#include <memory>
#include <vector>

namespace predmap {

/// Runs between ObjectDetection and ObjectTracker. A ball that rolls against a box, or two
/// people who walk side by side, are one connected region of the height map and so one
/// detection; the tracks of both were separate until then. For each detection, the
/// established tracks (seen for min_frames, last seen at most claim_unseen_frames frames ago) whose
/// predicted footprint (the last detection's cells moved to where the track is expected at
/// the new stamp) the detection covers by at least min_cover claim it together: every cell
/// goes to the footprint it lies in, and the cells in none or in several to the nearest
/// claimed cell through the detection (a breadth-first search from all footprints at
/// once). Each track's share becomes a detection of its own, if at least one of the claiming
/// tracks was seen whole (not cut by the image's or the grid's border,
/// Track::whole_detections; on top views every detection inside the grid) in min_frames
/// frames.
///
/// A track must be established because a fragment of one object would otherwise keep its
/// share of the object alive forever: a piece split off by noise for a frame or two. And one
/// claim must come from a track seen whole because an object that enters the camera's image
/// across its border can be seen in pieces for as long as it is cut (a box sliding in at the
/// far edge of a walking robot's view: its near face and its side, 20 frames): two tracks,
/// neither of a whole object. A track seen whole is an object of its own, so the rest of the
/// detection is another's.
class ObjectSplitting {
public:
  using Ptr = std::shared_ptr<ObjectSplitting>;

  struct Parameters {
    bool enabled = true;
    int min_frames = 10;          ///< samples a track's history needs before it claims a share
    int claim_unseen_frames = 1;  ///< frames since a claiming track was last detected
    float min_cover = 0.5f;       ///< share of the predicted footprint the detection must cover
  };

  ObjectSplitting() = default;
  explicit ObjectSplitting(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Splits the frame's objects in place (a split object is replaced by its first share,
  /// the others are appended); returns how many objects were split. The shares' tops are
  /// described with top_tolerance (describeTop): the detection's flat_top_tolerance.
  /// Throws predmap::Error if top_tolerance is negative or not finite.
  std::size_t split(const GridGeometry& grid, const std::vector<Track>& tracks, double stamp,
                    float top_tolerance, std::vector<Object>& objects);

private:
  struct Claim {
    int track;    // index in tracks
    Index shift;  // cells from the last detection to the prediction
  };
  /// The tracks whose predicted footprint the object covers (none unless one of them was seen
  /// whole in min_frames frames).
  void findClaims(const Object& o, const std::vector<Track>& tracks, double stamp,
                  float resolution);
  /// Assigns each cell of o to a claim (owner_ over o's bounding box); false if fewer than
  /// two claims end up with cells.
  bool assignCells(const std::vector<Track>& tracks);
  /// The share of claim c as an object.
  void makeShare(const GridGeometry& grid, const Object& o, int c, float top_tolerance,
                 Object& out) const;

  Parameters params_;
  std::vector<Claim> claims_;
  // o's bounding box as a raster: -2 outside o, -1 unassigned, -3 in several footprints,
  // else the claim that owns the cell.
  std::vector<int> owner_;
  Index box_lo_ = Index::Zero();
  int box_rows_ = 0, box_cols_ = 0;
  std::vector<int> queue_;
  std::vector<std::size_t> count_;  // cells per claim
  std::vector<Object> shares_;
};

}  // namespace predmap
