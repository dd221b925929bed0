#include <predmap/common/error.h>
#include <predmap/tracking/motion_predictor.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <tuple>

namespace predmap {

Eigen::Vector2f MotionModel::predict(double t) const {
  const double tau = std::min(t - t_ref, stop_tau);
  switch (kind) {
    case Kind::None:
    case Kind::Static: return origin;
    case Kind::Linear:
    case Kind::Parabolic:
      return origin +
             direction * static_cast<float>(half_acceleration * tau * tau + initial_speed * tau);
  }
  return origin;
}

Eigen::Vector2f MotionModel::velocity(double t) const {
  const double tau = t - t_ref;
  if (!dynamic() || tau >= stop_tau) return Eigen::Vector2f::Zero();
  return direction * static_cast<float>(2.0 * half_acceleration * tau + initial_speed);
}

float MotionModel::uncertainty(double t) const {
  if (kind == Kind::None) return std::numeric_limits<float>::infinity();
  const double fixed = rms_across * rms_across + view_sigma * view_sigma;
  if (kind == Kind::Static)
    return static_cast<float>(uncertainty_sigmas * std::sqrt(rms_along * rms_along + fixed));
  const double tau = std::min(t - t_ref, stop_tau);
  const Eigen::Vector3d x = kind == Kind::Parabolic ? Eigen::Vector3d(tau * tau, tau, 1.0)
                                                    : Eigen::Vector3d(tau, 1.0, 0.0);
  const double se2 = sigma_along * sigma_along * x.dot(inv_normal * x);
  return static_cast<float>(uncertainty_sigmas * std::sqrt(se2 + fixed));
}

void MotionPredictor::setParameters(const Parameters& p) {
  if (p.min_frames < 2)
    detail::throwInvalid("MotionPredictor", "min_frames", p.min_frames, "must be >= 2");
  if (!(p.static_distance >= 0.f) || !std::isfinite(p.static_distance))
    detail::throwInvalid("MotionPredictor", "static_distance", p.static_distance, "must be >= 0");
  if (!(p.linear_f_threshold >= 0.f) || !std::isfinite(p.linear_f_threshold))
    detail::throwInvalid("MotionPredictor", "linear_f_threshold", p.linear_f_threshold,
                         "must be >= 0");
  if (!(p.linear_tolerance >= 0.f) || !std::isfinite(p.linear_tolerance))
    detail::throwInvalid("MotionPredictor", "linear_tolerance", p.linear_tolerance, "must be >= 0");
  if (!(p.uncertainty_sigmas > 0.f) || !std::isfinite(p.uncertainty_sigmas))
    detail::throwInvalid("MotionPredictor", "uncertainty_sigmas", p.uncertainty_sigmas,
                         "must be > 0");
  if (!(p.window > 0.0) || !std::isfinite(p.window))
    detail::throwInvalid("MotionPredictor", "window", p.window, "must be finite and > 0");
  if (!(p.recency > 0.0) || !std::isfinite(p.recency))
    detail::throwInvalid("MotionPredictor", "recency", p.recency, "must be finite and > 0");
  if (!(p.change_ratio >= 1.f) || !std::isfinite(p.change_ratio))
    detail::throwInvalid("MotionPredictor", "change_ratio", p.change_ratio,
                         "must be finite and >= 1");
  if (!(p.noise_floor > 0.f) || !std::isfinite(p.noise_floor))
    detail::throwInvalid("MotionPredictor", "noise_floor", p.noise_floor, "must be finite and > 0");
  for (const auto& [name, value, positive] :
       {std::tuple<const char*, float, bool>{"sliding_deceleration", p.sliding_deceleration, false},
        {"sliding_sigma", p.sliding_sigma, true},
        {"rolling_deceleration", p.rolling_deceleration, false},
        {"rolling_sigma", p.rolling_sigma, true},
        {"shape_odds", p.shape_odds, true}})
    if (!std::isfinite(value) || !(positive ? value > 0.f : value >= 0.f))
      detail::throwInvalid("MotionPredictor", name, value,
                           positive ? "must be finite and > 0" : "must be finite and >= 0");
  params_ = p;
}

namespace {

void checkHistory(const TrackHistory& h) {
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (!std::isfinite(h[k].stamp) || !h[k].position.allFinite()) {
      std::ostringstream s;
      s << "MotionPredictor::fit: sample " << k << " (stamp " << h[k].stamp << ", position "
        << h[k].position.transpose() << ") is not finite";
      throw Error(s.str());
    }
    if (k > 0 && !(h[k].stamp > h[k - 1].stamp)) {
      std::ostringstream s;
      s << "MotionPredictor::fit: time stamps must increase: sample " << k << " at " << h[k].stamp
        << " s follows " << h[k - 1].stamp << " s";
      throw Error(s.str());
    }
  }
}

// Least squares of s ~ X theta by Newton's method, from the normal-equation sums (so that
// nothing is allocated): H = X^T X, b = X^T s, ss = s^T s. Gradient 2 (H theta - b),
// Hessian 2 H. The objective is quadratic, so the first step lands on the minimum; the loop
// ends when a step no longer changes theta. rss receives the residual sum of squares.
template <int P>
Eigen::Matrix<double, P, 1> newtonLeastSquares(const Eigen::Matrix<double, P, P>& H,
                                               const Eigen::Matrix<double, P, 1>& b, double ss,
                                               Eigen::Matrix<double, P, P>& inv_normal,
                                               double& rss) {
  const Eigen::LDLT<Eigen::Matrix<double, P, P>> ldlt(H);
  inv_normal = ldlt.solve(Eigen::Matrix<double, P, P>::Identity());
  Eigen::Matrix<double, P, 1> theta = Eigen::Matrix<double, P, 1>::Zero();
  for (int it = 0; it < 5; ++it) {
    const Eigen::Matrix<double, P, 1> gradient = H * theta - b;
    const Eigen::Matrix<double, P, 1> step = ldlt.solve(gradient);
    theta -= step;
    if (step.norm() <= 1e-12 * (1.0 + theta.norm())) break;
  }
  rss = std::max(0.0, theta.dot(H * theta) - 2.0 * theta.dot(b) + ss);
  return theta;
}

}  // namespace

void MotionPredictor::fit(const TrackHistory& history, MotionModel& model, MotionClass cls) const {
  fitImpl(history, model, cls, true);
}

void MotionPredictor::fitParabolic(const TrackHistory& history, MotionModel& model) const {
  fitImpl(history, model, MotionClass::Free, false);
}

void MotionPredictor::fitImpl(const TrackHistory& h, MotionModel& m, MotionClass cls,
                              bool allow_linear) const {
  checkHistory(h);
  m = MotionModel();
  m.uncertainty_sigmas = params_.uncertainty_sigmas;
  const int n = static_cast<int>(h.size());
  m.frames = n;
  if (n == 0) return;
  m.t_ref = m.since = h.back().stamp;
  m.origin = h.back().position;
  if (n < params_.min_frames) return;  // Kind::None
  // The window: the samples of the last `window` seconds, at least min_frames of them.
  int w0 = n - 1;
  while (w0 > 0 && h.back().stamp - h[w0 - 1].stamp < params_.window - 1e-6) --w0;
  w0 = std::min(w0, n - params_.min_frames);
  if (fitStatic(h, w0, m)) return;
  // Spread out, but not along any path: its tracked point jumped with its outline.
  if (!fitAlong(h, motionStart(h, w0), cls, allow_linear, m)) staticModel(h, w0, m);
}

double MotionPredictor::staticModel(const TrackHistory& h, int w0, MotionModel& m) const {
  const int n = static_cast<int>(h.size()), count = n - w0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = w0; k < n; ++k) mean += h[k].position.cast<double>();
  mean /= count;
  double spread = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k = w0; k < n; ++k) {
    const Eigen::Vector2d d = h[k].position.cast<double>() - mean;
    spread = std::max(spread, d.norm());
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov / count);
  m.kind = MotionModel::Kind::Static;
  m.physics = MotionModel::Physics::None;
  m.origin = mean.cast<float>();
  // Never below the noise floor: the centroid of a grid's cells is never exact.
  m.rms_along =
      std::max(double(params_.noise_floor), std::sqrt(std::max(0.0, eig.eigenvalues()[1])));
  m.rms_across = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  m.since = h[w0].stamp;
  m.frames = count;
  return spread;
}

bool MotionPredictor::fitStatic(const TrackHistory& h, int w0, MotionModel& m) const {
  MotionModel still = m;
  if (staticModel(h, w0, still) <= params_.static_distance) {
    m = still;
    return true;
  }
  const int n = static_cast<int>(h.size()), count = n - w0;
  // Stopped within the window (a box that came to rest): the last third of the samples
  // barely moves, relative to the static test's speed (static_distance over the window).
  const int recent = std::max(3, count / 3);
  if (recent >= count) return false;
  Eigen::Vector2d rmean = Eigen::Vector2d::Zero();
  for (int k = n - recent; k < n; ++k) rmean += h[k].position.cast<double>();
  rmean /= recent;
  double rspread = 0.0;
  for (int k = n - recent; k < n; ++k)
    rspread = std::max(rspread, (h[k].position.cast<double>() - rmean).norm());
  const double window = h.back().stamp - h[w0].stamp;
  const double rwindow = h.back().stamp - h[n - recent].stamp;
  if (rspread > params_.static_distance * rwindow / window) return false;
  m.kind = MotionModel::Kind::Static;
  m.origin = rmean.cast<float>();
  m.rms_along = m.rms_across = std::max(double(params_.noise_floor), rspread);
  m.since = h[n - recent].stamp;
  m.frames = recent;
  return true;
}

int MotionPredictor::motionStart(const TrackHistory& h, int w0) const {
  // One backward pass accumulates the weighted sums of a quadratic in time per axis,
  // x(tau) and y(tau) (no direction needed, so a turn shows as a misfit). The core, the
  // last third of the window (the paper's 0.3 s) but at least kCoreFrames samples, gives
  // the reference residual variance; each doubling of the span after it must stay within
  // change_ratio of it, so a change inside the window is found too.
  constexpr int kCoreFrames = 10;  // 14 degrees of freedom for the reference variance
  const int n = static_cast<int>(h.size());
  const double t_ref = h.back().stamp;
  const double core = (t_ref - h[w0].stamp) / 3.0;
  const Eigen::Vector2d p_ref = h.back().position.cast<double>();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> T = Eigen::Matrix<double, 3, 2>::Zero();
  double q = 0.0, wsum = 0.0;
  auto variance = [&](int count) {
    const Eigen::Matrix<double, 3, 2> theta = M.ldlt().solve(T);
    const double rss = std::max(0.0, q - theta.cwiseProduct(T).sum());
    return rss / wsum * count / std::max(1, count - 3) / 2.0;
  };
  const double floor = double(params_.noise_floor) * params_.noise_floor;
  double reference = -1.0, next_span = 0.0;
  int start = n - 1;
  for (int k = n - 1; k >= 0; --k) {
    const double age = t_ref - h[k].stamp;
    const double w = weight(age);
    const Eigen::Vector3d x(age * age, -age, 1.0);
    const Eigen::Vector2d p = h[k].position.cast<double>() - p_ref;
    M += w * x * x.transpose();
    T += w * x * p.transpose();
    q += w * p.squaredNorm();
    wsum += w;
    const int count = n - k;
    if (reference < 0.0) {
      start = k;
      if ((count >= kCoreFrames && age >= core) || k == 0) {
        reference = std::max(floor, variance(count));
        next_span = 2.0 * std::max(age, 1e-3);
      }
    } else if (k == 0 || age >= next_span) {
      if (variance(count) > params_.change_ratio * reference) break;
      start = k;
      next_span *= 2.0;
    }
  }
  return start;
}

bool MotionPredictor::fitAlong(const TrackHistory& h, int first, MotionClass cls, bool allow_linear,
                               MotionModel& m) const {
  const int n = static_cast<int>(h.size()), count = n - first;
  m.since = h[first].stamp;
  m.frames = count;
  // Two passes, one weight each per sample: the weighted moments about the last sample
  // (mean and covariance), then, along the principal axis, the normal equations. Weights
  // are normalized to a mean of one, so that the sums count samples.
  const Eigen::Vector2d p_ref = h.back().position.cast<double>();
  double wsum = 0.0;
  Eigen::Vector2d first_moment = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second_moment = Eigen::Matrix2d::Zero();
  for (int k = first; k < n; ++k) {
    const double w = weight(m.t_ref - h[k].stamp);
    const Eigen::Vector2d d = h[k].position.cast<double>() - p_ref;
    wsum += w;
    first_moment += w * d;
    second_moment += w * d * d.transpose();
  }
  const Eigen::Vector2d offset = first_moment / wsum;
  const Eigen::Vector2d mean = p_ref + offset;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(second_moment / wsum -
                                                           offset * offset.transpose());
  // Principal axis (total least squares), oriented from the first sample to the last.
  Eigen::Vector2d dir = eig.eigenvectors().col(1);
  if ((h.back().position - h[first].position).cast<double>().dot(dir) < 0.0) dir = -dir;
  m.rms_across = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));

  // Normal-equation sums of the parabola s = A tau^2 + B tau + C; the line's are their
  // lower-right 2x2 block.
  const double wscale = count / wsum;
  Eigen::Matrix3d H3 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
  double ss = 0.0;
  for (int k = first; k < n; ++k) {
    const double tau = h[k].stamp - m.t_ref;
    const double w = wscale * weight(-tau);
    const double sk = (h[k].position.cast<double>() - mean).dot(dir);
    const Eigen::Vector3d x(tau * tau, tau, 1.0);
    H3 += w * x * x.transpose();
    b3 += w * x * sk;
    ss += w * sk * sk;
  }
  Eigen::Matrix3d inv3;
  Eigen::Matrix2d inv2;
  double rss3 = 0.0, rss2 = 0.0;
  Eigen::Vector3d par = newtonLeastSquares<3>(H3, b3, ss, inv3, rss3);
  const Eigen::Matrix2d H2 = H3.bottomRightCorner<2, 2>();
  const Eigen::Vector2d b2 = b3.tail<2>();
  const Eigen::Vector2d lin = newtonLeastSquares<2>(H2, b2, ss, inv2, rss2);
  // It moves only if a line explains its positions significantly better than standing still
  // (see the class comment) and travels far enough: twice the static distance over its span,
  // as far as a jitter-free line whose samples the static test lets lie that far from their
  // mean (a tracked point that drifts a few centimetres while the map fills in an object's
  // outline does not move).
  const double span = h.back().stamp - h[first].stamp;
  if (allow_linear &&
      (!movesAlongLine(ss, rss2, count) || std::abs(lin[0]) * span < 2.0 * params_.static_distance))
    return false;
  double noise3 = count > 3 ? rss3 / (count - 3) : 0.0;
  // (A track spanning absurd stamps can overflow the sums: such a fit gets no prior and
  // falls back to the line below.)
  if (cls != MotionClass::Free && par.allFinite() && std::isfinite(noise3 * inv3(0, 0))) {
    noise3 = std::max(noise3, double(params_.noise_floor) * params_.noise_floor);
    passivePrior(
        H3, b3, ss, noise3,
        cls == MotionClass::Sliding ? MotionModel::Physics::Sliding : MotionModel::Physics::Rolling,
        par, inv3, rss3, m);
  }

  // The line, unless the curvature explains significantly more than the noise: an F test
  // of the quadratic term, F = (RSS_line - RSS_parabola) / (RSS_parabola / (n - 3)). A
  // difference below linear_tolerance (RMS, metres) counts as none (noise-free tracks).
  // A passive object's parabola carries its prior and is kept.
  const double gain = std::max(0.0, rss2 - rss3);
  const bool no_gain = gain <= count * double(params_.linear_tolerance) * params_.linear_tolerance;
  const double f = count > 3 && rss3 > 0.0 ? gain / (rss3 / (count - 3))
                                           : std::numeric_limits<double>::infinity();
  const bool linear =
      !par.allFinite() || (allow_linear && m.physics == MotionModel::Physics::None &&
                           (no_gain || f <= params_.linear_f_threshold));
  double C = 0.0;
  if (linear) {
    m.physics = MotionModel::Physics::None;
    m.kind = MotionModel::Kind::Linear;
    m.half_acceleration = 0.0;
    m.initial_speed = lin[0];
    C = lin[1];
    m.rms_along = std::sqrt(rss2 / count);
    m.sigma_along = count > 2 ? std::sqrt(rss2 / (count - 2)) : 0.0;
    m.inv_normal.topLeftCorner<2, 2>() = inv2;
  } else {
    m.kind = MotionModel::Kind::Parabolic;
    m.half_acceleration = par[0];
    m.initial_speed = par[1];
    C = par[2];
    m.rms_along = std::sqrt(rss3 / count);
    m.sigma_along = std::sqrt(noise3);
    m.inv_normal = inv3;
    // Decelerating (acceleration against the velocity): rest at the turning point. A
    // turning point already in the past means the object stopped: it rests from now.
    if (m.half_acceleration * m.initial_speed < 0.0)
      m.stop_tau = std::max(0.0, -m.initial_speed / (2.0 * m.half_acceleration));
    else if (m.initial_speed < 0.0 && m.half_acceleration <= 0.0)
      m.stop_tau = 0.0;  // moving backwards along the fit: at rest
  }
  if (m.kind == MotionModel::Kind::Linear && m.initial_speed < 0.0)
    m.initial_speed = 0.0;  // oriented along the motion
  m.direction = dir.cast<float>();
  m.origin = (mean + dir * C).cast<float>();
  return true;
}

bool MotionPredictor::movesAlongLine(double rss_still, double rss_line, int count) const {
  if (count <= 2) return true;  // no residual to judge by (min_frames = 2)
  // Student's t at 97.5% (two-sided 95%) for 1-10 degrees of freedom, then 1.96 + 2.4 / dof
  // (within 0.01 of the table beyond).
  static constexpr double kT[] = {12.706, 4.303, 3.182, 2.776, 2.571,
                                  2.447,  2.365, 2.306, 2.262, 2.228};
  const int dof = count - 2;
  const double t = dof <= 10 ? kT[dof - 1] : 1.96 + 2.4 / dof;
  const double floor = double(params_.noise_floor) * params_.noise_floor;
  const double noise = std::max(rss_line / dof, floor);
  return std::max(0.0, rss_still - rss_line) / noise > t * t;
}

void MotionPredictor::passivePrior(const Eigen::Matrix3d& H3, const Eigen::Vector3d& b3, double ss,
                                   double noise, MotionModel::Physics guess, Eigen::Vector3d& par,
                                   Eigen::Matrix3d& inv3, double& rss3, MotionModel& m) const {
  // The data's quadratic term A (s = A tau^2 + ...) is Gaussian about the truth with
  // variance noise (X^T X)^-1_00; under a prior N(mu, s^2) it is N(mu, v + s^2) (the
  // other terms have flat priors, the same under both hypotheses). The more probable prior
  // (that likelihood times the shape's odds) wins, and the posterior is the least squares
  // with the prior as one more observation.
  const double v = noise * inv3(0, 0);
  struct Prior {
    MotionModel::Physics physics;
    double mu, sigma;
  };
  // A = -deceleration / 2 along the motion.
  const Prior priors[2] = {{MotionModel::Physics::Sliding, -0.5 * params_.sliding_deceleration,
                            0.5 * params_.sliding_sigma},
                           {MotionModel::Physics::Rolling, -0.5 * params_.rolling_deceleration,
                            0.5 * params_.rolling_sigma}};
  const Prior* best = &priors[guess == MotionModel::Physics::Rolling ? 1 : 0];
  double best_ll = -std::numeric_limits<double>::infinity();
  for (const Prior& p : priors) {
    const double var = v + p.sigma * p.sigma;
    const double ll = -0.5 * (par[0] - p.mu) * (par[0] - p.mu) / var - 0.5 * std::log(var) +
                      (p.physics == guess ? std::log(double(params_.shape_odds)) : 0.0);
    if (ll > best_ll) best_ll = ll, best = &p;
  }
  const double lambda = noise / (best->sigma * best->sigma);
  Eigen::Matrix3d H = H3;
  Eigen::Vector3d b = b3;
  H(0, 0) += lambda;
  b[0] += lambda * best->mu;
  double rss_prior = 0.0;
  par = newtonLeastSquares<3>(H, b, ss + lambda * best->mu * best->mu, inv3, rss_prior);
  rss3 = std::max(0.0, par.dot(H3 * par) - 2.0 * par.dot(b3) + ss);  // of the data alone
  m.physics = best->physics;
}

}  // namespace predmap
