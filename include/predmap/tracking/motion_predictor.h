#pragma once
/// \file motion_predictor.h
/// \brief MotionPredictor: static / dynamic classification and the paper's motion models
/// (a principal-axis direction, a parabola or a line along it, a stopping point), with an
/// uncertainty that grows with the horizon.

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace predmap {

/// One tracked position (Object::trackedPoint, on the floor plane) and its time stamp.
struct TrackSample {
  double stamp = 0.0;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();
  /// The detection was cut by the image's or the grid's border (Object::at_view_edge): a
  /// biased position.
  bool partial = false;
  /// A partial detection's far reach and whether the view moved (Object::far_reach,
  /// view_moved; NaN, false when unknown): the tracker places partial samples whose far
  /// faces stand still while the view moves where the object stands.
  std::array<float, 16> far_reach{NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN,  // Object's 16
                                  NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  bool view_moved = false;
};
using TrackHistory = std::vector<TrackSample>;

/// How a track's motion is fitted: as something that moves by itself, or as a passive
/// object that only friction acts on once it was pushed or thrown, with the tracker's guess
/// from its shape of how it moves (a tall object is free; a flat top slides, a dome rolls).
enum class MotionClass {
  Free,     ///< people, robots: the paper's line or parabola, chosen by an F test
  Sliding,  ///< passive and flat-topped (a box): probably sliding with kinetic friction
  Rolling,  ///< passive and round (a ball): probably rolling
};

/// A fitted motion, valid from its reference time (the track's last sample) on.
struct MotionModel {
  enum class Kind {
    None,       ///< too few frames: no prediction, not dynamic
    Static,     ///< has not moved considerably over the window
    Linear,     ///< constant velocity along the direction
    Parabolic,  ///< constant acceleration along the direction, s = A t^2 + B t
  };
  /// The deceleration prior a passive object's parabola was fitted with.
  enum class Physics {
    None,     ///< no prior (a free object, or a static one)
    Sliding,  ///< kinetic friction: metres per second squared
    Rolling,  ///< rolling resistance: hundredths of a metre per second squared
  };
  Kind kind = Kind::None;
  Physics physics = Physics::None;
  double t_ref = 0.0;  ///< time of the last sample
  double since = 0.0;  ///< stamp of the oldest sample the fit used (where the motion began)
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();      ///< fitted position at t_ref
  Eigen::Vector2f direction = Eigen::Vector2f::UnitX();  ///< unit, along the motion
  /// The distance along direction is s(tau) = half_acceleration tau^2 + initial_speed tau,
  /// tau = t - t_ref (the paper's s = A tau^2 + B tau: A is half the acceleration, m/s^2,
  /// negative when decelerating; B the speed at t_ref, m/s).
  double half_acceleration = 0.0;
  double initial_speed = 0.0;
  /// Decelerating motions rest from tau = stop_tau on (at the stopping point); +inf if not.
  double stop_tau = std::numeric_limits<double>::infinity();
  double rms_along =
      0.0;  ///< residual of the chosen fit along the direction (static: >= noise_floor), m
  double rms_across = 0.0;  ///< spread of the positions across the direction, m
  int frames = 0;           ///< samples the fit used
  /// (X^T X)^-1 of the chosen fit's design (3x3 for the parabola; the top-left 2x2 block
  /// for the line, in the order (B, C)), for the prediction's standard error.
  Eigen::Matrix3d inv_normal = Eigen::Matrix3d::Zero();
  double sigma_along = 0.0;  ///< residual standard deviation (RSS / (n - parameters))^0.5
  /// How far the tracked point may lie from the object's centre when only part of it is
  /// seen (Track::view_bias, set by the tracker), m: a part of the uncertainty at every
  /// horizon that no fit to the track can see.
  double view_sigma = 0.0;
  double uncertainty_sigmas = 2.0;

  bool dynamic() const { return kind == Kind::Linear || kind == Kind::Parabolic; }
  bool valid() const { return kind != Kind::None; }
  /// Position at time t (for t >= t_ref: prediction; never beyond the stopping point).
  Eigen::Vector2f predict(double t) const;
  /// Velocity at time t (zero after the stopping point and for static objects).
  Eigen::Vector2f velocity(double t) const;
  /// Radius around predict(t) that holds the object's centre with about
  /// uncertainty_sigmas standard deviations: the fit's standard error of prediction at
  /// that horizon (a static object's spread), the spread across the direction and
  /// view_sigma, combined as independent errors.
  float uncertainty(double t) const;
  /// The stopping point, for decelerating motions (else the position at t_ref).
  Eigen::Vector2f stopPoint() const {
    return predict(t_ref + (std::isinf(stop_tau) ? 0.0 : stop_tau));
  }
};

/// Fits MotionModels to track histories (the paper's section IV-B), over the whole track
/// since its motion last changed.
///
/// - The window is the samples of the last `window` seconds. Static when every one of them
///   lies within static_distance of their mean, or when the last third of them moved less
///   than that distance scaled to their share of the window (it came to rest within it), or
///   when they do not move along a line significantly: an F test of the line's fit against
///   standing still, F = (RSS_still - RSS_line) / (RSS_line / (n - 2)) (noise at least
///   noise_floor) at the 95% point of F(1, n - 2), or when that line travels less than twice
///   static_distance over the fit's span. A thin object whose ends come and go with the depth
///   noise has a centroid that jumps by centimetres from frame to frame, back and forth, and
///   one whose outline the online map fills in drifts a little one way; a moving object's
///   follows its path within millimetres.
/// - Older samples join the fit while they are one motion with the latest: going back in
///   doubling steps from the core (the window's last third, the paper's 0.3 s, >= 10
///   samples), the residual variance of one constant-acceleration path (per axis) stays
///   within change_ratio of the core's, so a change within the window is found too. Samples older
///   than the window weigh less with their age (recency), so a slowly changing motion is followed.
/// - Direction: the principal axis of the positions (a total least-squares line), oriented
///   along the motion, so motion along any axis is handled alike.
/// - The positions projected on it are fitted with s(tau) = A tau^2 + B tau + C by Newton's
///   method on the least-squares objective (its Hessian is constant, so the first step is
///   exact; the loop stops when a step changes nothing) and with the line s = B tau + C.
/// - The line is used unless the quadratic term is statistically significant (an F test
///   against the fit's own residuals): the curvature of a near-linear motion (a rolling
///   ball) is ill-determined from a grid and would swamp the prediction.
/// - A passive object (MotionClass::Sliding or Rolling) always decelerates: its quadratic
///   term gets a Gaussian prior, sliding (friction, metres per second squared) or rolling
///   (a fiftieth of one), whichever is more probable given the data (the marginal likelihood
///   of the fitted quadratic term times shape_odds for the shape's guess), and the
///   parabola is the posterior's. A short track is then predicted to stop where such an
///   object would; a long one is ruled by its data (a flat-topped cart on wheels rolls).
/// - A decelerating parabola stops at tau = -B / (2A) and stays there: never backwards.
class MotionPredictor {
public:
  struct Parameters {
    /// Fewer samples give MotionModel::Kind::None.
    int min_frames = 3;
    /// A track whose samples all lie within this distance of their mean is static, m.
    float static_distance = 0.03f;
    /// The line is chosen unless the parabola's quadratic term is significant: its F
    /// statistic (the drop in residual sum of squares over the parabola's residual
    /// variance) must exceed this (about the 99% point of F(1, 7): 10 frames).
    float linear_f_threshold = 12.f;
    /// ... and the drop in RMS residual must exceed this, m (for noise-free tracks).
    float linear_tolerance = 0.0005f;
    /// Width of the uncertainty radius in standard deviations.
    float uncertainty_sigmas = 2.f;
    /// The paper's window, s: the static tests judge its samples; older ones join the fit
    /// only while they are one motion with it.
    double window = 1.0;
    /// Samples older than the window weigh exp(-(age - window) / recency), s.
    double recency = 5.0;
    /// Older samples are one motion with the latest while their residual variance about
    /// one constant-acceleration path is at most this many times the core's (see above).
    float change_ratio = 4.f;
    /// Centroid noise assumed at the least, m (a grid's centroids are never exact).
    float noise_floor = 0.002f;
    /// Passive objects' deceleration priors, m/s^2 (mean and standard deviation): a box
    /// sliding with kinetic friction mu = 0.1-0.6 (mu g = 1-6 m/s^2); a ball rolling with
    /// a rolling-resistance coefficient c of 0.002-0.02 (hard floor to carpet: c g =
    /// 0.02-0.2 m/s^2; fig5's ball 0.003, the random scenes' 0.005-0.02). The rolling prior
    /// is centred on that range's geometric middle (c = 0.0063) and reaches its top at
    /// 2 sigma, so that a short track's predicted spread holds the truth (issue 16 item 2).
    float sliding_deceleration = 3.f, sliding_sigma = 2.f;
    float rolling_deceleration = 0.06f, rolling_sigma = 0.06f;
    /// Prior odds of the shape's guess (MotionClass) against the other passive motion.
    float shape_odds = 10.f;
  };

  MotionPredictor() = default;
  explicit MotionPredictor(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Fits model to the history (oldest first). Throws predmap::Error if time stamps do
  /// not strictly increase or a position or stamp is not finite (naming the sample).
  void fit(const TrackHistory& history, MotionModel& model,
           MotionClass cls = MotionClass::Free) const;

  /// Fits only the free parabola (no linear fallback, no prior): for comparing the models.
  void fitParabolic(const TrackHistory& history, MotionModel& model) const;

private:
  void fitImpl(const TrackHistory& history, MotionModel& model, MotionClass cls,
               bool allow_linear) const;
  /// The static tests on the window [w0, n); true if model was made static.
  bool fitStatic(const TrackHistory& h, int w0, MotionModel& m) const;
  /// The oldest sample that is one motion with the window [w0, n).
  int motionStart(const TrackHistory& h, int w0) const;
  /// The line or parabola along the principal axis of the samples [first, n); false (m
  /// unfinished) when allow_linear and the line does not move significantly.
  bool fitAlong(const TrackHistory& h, int first, MotionClass cls, bool allow_linear,
                MotionModel& m) const;
  /// Whether a line explains the positions along the axis significantly better than standing
  /// still (see the class comment); the residual sums of squares of both, count samples.
  bool movesAlongLine(double rss_still, double rss_line, int count) const;
  /// m made static at the mean of the samples [w0, n); returns their largest distance
  /// from that mean.
  double staticModel(const TrackHistory& h, int w0, MotionModel& m) const;
  /// A passive object's parabola: the deceleration prior that explains the data better,
  /// and the posterior parabola under it (par, inv3 and rss3 replaced; m.physics set).
  void passivePrior(const Eigen::Matrix3d& H3, const Eigen::Vector3d& b3, double ss, double noise,
                    MotionModel::Physics guess, Eigen::Vector3d& par, Eigen::Matrix3d& inv3,
                    double& rss3, MotionModel& m) const;
  double weight(double age) const {
    return age <= params_.window ? 1.0 : std::exp(-(age - params_.window) / params_.recency);
  }
  Parameters params_;
};

}  // namespace predmap
