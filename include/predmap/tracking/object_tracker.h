#pragma once
/// \file object_tracker.h
/// \brief ObjectTracker: frame-to-frame association of objects by the paper's Gaussian
/// score and an optimal assignment, with stable track ids and histories.

#include <predmap/tracking/assignment.h>
#include <predmap/tracking/motion_predictor.h>
#include <predmap/tracking/object_detection.h>

#include <memory>
#include <vector>

namespace predmap {

/// One tracked object.
struct Track {
  int id = 0;  ///< stable over the track's life, never reused
  /// Oldest first: the last full_rate_samples samples, and before them one per history_spacing
  /// back to history_seconds (the motion model fits the whole motion, not a window).
  TrackHistory history;
  Object last;               ///< the latest detection
  int unseen = 0;            ///< frames since it was last detected
  MotionModel model;         ///< fitted after each update in which it was seen
  float max_height = 0.f;    ///< the highest it has risen above its support, m
  int detections = 0;        ///< frames it was detected in
  int flat_detections = 0;   ///< ... with a flat top (Object::top_share >= flat_top_share)
  int whole_detections = 0;  ///< ... not cut by a border (!Object::at_view_edge)
  /// How its motion is fitted: free if it ever rose above passive_max_height, else by
  /// the shape it showed in most detections (a flat top slides, a dome rolls).
  MotionClass motion_class = MotionClass::Free;
  /// The RMS distance between the two estimates of its centre, its top's centre and its
  /// cells' centroid, over its last full_rate_samples detections, m. They agree when the object is
  /// seen whole and part when the camera sees only its near side (a ball's centroid leans
  /// toward the camera by about a third of its radius), so this is how far the tracked point
  /// may be from the true centre; the motion model's uncertainty carries it (view_sigma).
  float view_bias = 0.f;
};

/// Associates each frame's objects with the tracks of the previous frames.
///
/// The score of an object o and a track p is S = score_scale exp(-score_falloff r^2) (the
/// paper's S = a exp(-k r^2); r: the distance on the
/// floor plane from the object's tracked point (Object::trackedPoint: the centre of its top
/// when that is a flat top seen well, else its centroid)
/// to where the track's motion model predicts it at the new stamp; for a static or new
/// track, its last tracked point). The globally best
/// assignment maximizes the total score; pairs with S below min_score are never
/// associated, so objects can appear (new tracks) and disappear (tracks end after
/// keep_unseen_frames frames without a detection). Solved by Assignment on cost
/// score_scale - S with non-assignment cost (score_scale - min_score) / 2.
class ObjectTracker {
public:
  using Ptr = std::shared_ptr<ObjectTracker>;

  struct Parameters {
    double score_scale = 1.0;     ///< the score of a perfect match (the paper's a)
    double score_falloff = 50.0;  ///< 1/m^2 (the paper's k): S = score_scale / e at r = 0.14 m
    double min_score = 0.1;       ///< pairs below (r > 0.21 m for the defaults) are not associated
    /// The latest samples kept at the full rate, and the detections view_bias averages over
    /// (the paper's f_max; 1 s at 30 fps).
    int full_rate_samples = 30;
    /// Older samples are kept one per history_spacing, back to history_seconds, s.
    double history_seconds = 10.0;
    double history_spacing = 0.1;
    /// A track never higher than this is a passive object (a box, a ball: friction
    /// decelerates it); a higher one moves by itself (a person, MotionClass::Free), m.
    float passive_max_height = 0.6f;
    /// A passive object whose top covers at least this share of its cells in most of its
    /// detections is flat-topped (MotionClass::Sliding), else round (Rolling).
    float flat_top_share = 0.55f;
    /// The motion model's view_sigma is this many times the track's view_bias: the tracked
    /// point of a partly seen object lies further from the true centre than the two
    /// estimates lie apart (a ball's centroid 1.7 times as far in the median, 2 times for
    /// two thirds of the balls, through the simulated head camera: docs/results.md,
    /// "Calibrated uncertainty").
    float view_bias_scale = 2.f;
    /// A track's partly seen samples (Object::at_view_edge) before its latest whole one are
    /// left out of its motion fit once it has this many samples seen whole: an object
    /// entering the image at its side has a centroid that runs ahead of it while more of it
    /// comes into view (a rolling ball fitted as accelerating). Until then every sample is
    /// fitted, the best there is; so are those of an object leaving the view, whose model
    /// must follow the detections that association compares it with. A fit to the whole
    /// samples that is not moving gives way to the fit to all of them: a few whole samples
    /// at the end of a slide look static while the partly seen ones before them moved.
    /// Partly seen samples whose far faces (Object::far_reach) stood still for 0.3 s
    /// or more while a moving border cut more or less of the object are placed where it
    /// stands, at once, before and after whole ones: a turning head reveals a standing box,
    /// and its centroid moves with the border.
    int whole_samples = 5;
    int keep_unseen_frames = 5;  ///< frames a track survives without a detection
    /// With more object-track pairs than this, candidate pairs are gated with a FLANN k-d
    /// tree over where the tracks are looked for (radius where S = min_score) and the
    /// assignment is solved per connected group of candidates: near n log n plus small solves.
    long gating_min_pairs = 1024;
    /// The frame interval score_falloff is sized for, s. A track without a motion model (new, or
    /// static) is looked for at its last tracked point, so at a longer interval (a lower
    /// frame rate, a dropped frame) its gate grows with the interval: score_falloff / (interval /
    /// gate_interval)^2. A new box seen at 7.5 fps moves four times as far per frame.
    double gate_interval = 1.0 / 30.0;
  };

  ObjectTracker() : ObjectTracker(Parameters()) {}
  explicit ObjectTracker(const Parameters& p, const MotionPredictor::Parameters& m = {});
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);

  /// One frame. Throws predmap::Error (and changes nothing) if stamp is not finite or not
  /// later than the previous frame's.
  void update(const std::vector<Object>& objects, double stamp);

  const std::vector<Track>& tracks() const { return tracks_; }
  /// Where a track is looked for at stamp: its motion model's prediction, or for a static
  /// or new track its last tracked point.
  static Eigen::Vector2f expectedPosition(const Track& t, double stamp) {
    if (t.model.dynamic()) return t.model.predict(stamp);
    return t.history.empty() ? Eigen::Vector2f(t.last.centroid.head<2>())
                             : t.history.back().position;
  }
  /// The track each of the last update's objects was assigned to (its index in tracks()).
  const std::vector<int>& objectTracks() const { return object_track_; }
  /// The grid the detections come from moved by `by` cells (its new origin is the old one
  /// plus by): each track's last detection keeps its map position, its cell indices move by
  /// -by. Positions, histories and motion models are in map coordinates and stay.
  void moveGrid(const Index& by);
  void reset();

private:
  void assignDense(const std::vector<Object>& objects);
  void assignGated(const std::vector<Object>& objects);
  /// Updates a track's height, shape votes, motion class and view bias with its new detection.
  void classify(Track& t, const Object& o) const;
  /// Appends a sample to a track's history and thins out its older part.
  void appendSample(TrackHistory& h, const TrackSample& sample) const;
  /// The samples a track's motion is fitted to: its history with the partial samples that
  /// the view explains placed where the object stood (placeViewMotion), and (in whole_)
  /// without the partial samples before its latest whole one once it has whole_samples whole
  /// samples. refit: the samples before that last step (a fit to them may keep a moving
  /// track moving).
  const TrackHistory& fitSamples(const TrackHistory& h, const TrackHistory*& refit);
  /// Where the run of partial samples [a, b] starts to show an object standing still while
  /// the border cut more or less of it (a head turning past a box): the first sample of the
  /// run's last window (at least 0.3 of a window long) over which its far reaches stayed
  /// within the static test's reach (see the implementation); SIZE_MAX if they did not.
  std::size_t viewExplains(const TrackHistory& h, std::size_t a, std::size_t b) const;
  /// Fills view_ with h, the partial samples that the view explains placed where the
  /// object stood (at the whole sample after the run, else at the run's latest);
  /// false (view_ untouched) when none is explained.
  bool placeViewMotion(const TrackHistory& h);
  std::size_t historyCapacity() const;

  Parameters params_;
  MotionPredictor predictor_;
  std::vector<Track> tracks_;
  std::vector<int> object_track_;
  Assignment solver_;
  AssignmentResult result_;
  Eigen::MatrixXd cost_;
  std::vector<char> seen_;  // per track: detected this frame
  std::vector<Eigen::Vector2f, Eigen::aligned_allocator<Eigen::Vector2f>>
      expected_;           // per track: where it is looked for
  std::vector<double> k_;  // per track: the score's k at this frame's interval
  std::vector<Eigen::Vector2f, Eigen::aligned_allocator<Eigen::Vector2f>>
      points_;                   // per object: its tracked point
  std::vector<int> new_index_;   // track index after removing ended tracks
  std::vector<int> row_to_col_;  // the frame's association: track index per object, or -1
  TrackHistory whole_;           // a track's whole samples, when its partial ones are left out
  TrackHistory view_;            // a track's samples, its explained partial runs placed
  int next_id_ = 1;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
};

}  // namespace predmap
