#pragma once
/// \file motion_predictor.h
/// \brief MotionPredictor: static / dynamic classification and the paper's motion models
/// (a principal-axis direction, a parabola or a line along it, a stopping point), with an
/// uncertainty that grows with the horizon.

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <vector>

namespace predmap {

/// One tracked position (the object's centroid on the floor plane) and its time stamp.
struct TrackSample {
  double stamp = 0.0;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();
};
using TrackHistory = std::vector<TrackSample>;

/// A fitted motion, valid from its reference time (the track's last sample) on.
struct MotionModel {
  enum class Kind {
    None,       ///< too few frames: no prediction, not dynamic
    Static,     ///< has not moved considerably over the window
    Linear,     ///< constant velocity along the direction
    Parabolic,  ///< constant acceleration along the direction, s = A t^2 + B t
  };
  Kind kind = Kind::None;
  double t_ref = 0.0;                                    ///< time of the last sample
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();      ///< fitted position at t_ref
  Eigen::Vector2f direction = Eigen::Vector2f::UnitX();  ///< unit, along the motion
  double A = 0.0, B = 0.0;  ///< s(tau) = A tau^2 + B tau along direction, tau = t - t_ref
  /// Decelerating motions rest from tau = stop_tau on (at the stopping point); +inf if not.
  double stop_tau = std::numeric_limits<double>::infinity();
  double rms_along = 0.0;   ///< residual of the chosen fit along the direction, m
  double rms_across = 0.0;  ///< spread of the positions across the direction, m
  int frames = 0;
  /// (X^T X)^-1 of the chosen fit's design (3x3 for the parabola; the top-left 2x2 block
  /// for the line, in the order (B, C)), for the prediction's standard error.
  Eigen::Matrix3d inv_normal = Eigen::Matrix3d::Zero();
  double sigma_along = 0.0;  ///< residual standard deviation (RSS / (n - parameters))^0.5
  double uncertainty_sigmas = 2.0;

  bool dynamic() const { return kind == Kind::Linear || kind == Kind::Parabolic; }
  bool valid() const { return kind != Kind::None; }
  /// Position at time t (for t >= t_ref: prediction; never beyond the stopping point).
  Eigen::Vector2f predict(double t) const;
  /// Velocity at time t (zero after the stopping point and for static objects).
  Eigen::Vector2f velocity(double t) const;
  /// Radius around predict(t) that holds the object's centre with about
  /// uncertainty_sigmas standard deviations: the fit's standard error of prediction at
  /// that horizon combined with the spread across the direction.
  float uncertainty(double t) const;
  /// The stopping point, for decelerating motions (else the position at t_ref).
  Eigen::Vector2f stopPoint() const { return predict(t_ref + (std::isinf(stop_tau) ? 0.0 : stop_tau)); }
};

/// Fits MotionModels to track histories (the paper's section IV-B).
///
/// - Static when every sample lies within static_distance of the samples' mean, or when
///   the last third of them moved less than that distance scaled to their share of the
///   window (the object came to rest within it).
/// - Direction: the principal axis of the positions (a total least-squares line), oriented
///   along the motion, so motion along any axis is handled alike.
/// - The positions projected on it are fitted with s(tau) = A tau^2 + B tau + C by Newton's
///   method on the least-squares objective (its Hessian is constant, so the first step is
///   exact; the loop stops when a step changes nothing) and with the line s = B tau + C.
/// - The line is used unless the quadratic term is statistically significant (an F test
///   against the fit's own residuals): the curvature of a near-linear motion (a rolling
///   ball) is ill-determined from a grid and would swamp the prediction.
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
  };

  MotionPredictor() = default;
  explicit MotionPredictor(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Fits model to the history. Throws predmap::Error if time stamps do not strictly
  /// increase or a position or stamp is not finite (naming the sample).
  void fit(const TrackHistory& history, MotionModel& model) const;

  /// Fits only the parabola (no linear fallback): for comparing the two models.
  void fitParabolic(const TrackHistory& history, MotionModel& model) const;

private:
  void fitImpl(const TrackHistory& history, MotionModel& model, bool allow_linear) const;
  Parameters params_;
};

}  // namespace predmap
