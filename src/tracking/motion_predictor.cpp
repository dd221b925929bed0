#include <predmap/common/error.h>
#include <predmap/tracking/motion_predictor.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>

namespace predmap {

Eigen::Vector2f MotionModel::predict(double t) const {
  const double tau = std::min(t - t_ref, stop_tau);
  switch (kind) {
    case Kind::None:
    case Kind::Static: return origin;
    case Kind::Linear:
    case Kind::Parabolic: return origin + direction * static_cast<float>(A * tau * tau + B * tau);
  }
  return origin;
}

Eigen::Vector2f MotionModel::velocity(double t) const {
  const double tau = t - t_ref;
  if (!dynamic() || tau >= stop_tau) return Eigen::Vector2f::Zero();
  return direction * static_cast<float>(2.0 * A * tau + B);
}

float MotionModel::uncertainty(double t) const {
  if (kind == Kind::None) return std::numeric_limits<float>::infinity();
  if (kind == Kind::Static) return static_cast<float>(uncertainty_sigmas * (rms_along + rms_across));
  const double tau = std::min(t - t_ref, stop_tau);
  const Eigen::Vector3d x = kind == Kind::Parabolic ? Eigen::Vector3d(tau * tau, tau, 1.0)
                                                    : Eigen::Vector3d(tau, 1.0, 0.0);
  const double se2 = sigma_along * sigma_along * x.dot(inv_normal * x);
  return static_cast<float>(uncertainty_sigmas * std::sqrt(se2 + rms_across * rms_across));
}

void MotionPredictor::setParameters(const Parameters& p) {
  if (p.min_frames < 2) detail::throwInvalid("MotionPredictor", "min_frames", p.min_frames, "must be >= 2");
  if (!(p.static_distance >= 0.f) || !std::isfinite(p.static_distance))
    detail::throwInvalid("MotionPredictor", "static_distance", p.static_distance, "must be >= 0");
  if (!(p.linear_f_threshold >= 0.f) || !std::isfinite(p.linear_f_threshold))
    detail::throwInvalid("MotionPredictor", "linear_f_threshold", p.linear_f_threshold, "must be >= 0");
  if (!(p.linear_tolerance >= 0.f) || !std::isfinite(p.linear_tolerance))
    detail::throwInvalid("MotionPredictor", "linear_tolerance", p.linear_tolerance, "must be >= 0");
  if (!(p.uncertainty_sigmas > 0.f) || !std::isfinite(p.uncertainty_sigmas))
    detail::throwInvalid("MotionPredictor", "uncertainty_sigmas", p.uncertainty_sigmas, "must be > 0");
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
                                               Eigen::Matrix<double, P, P>& inv_normal, double& rss) {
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

void MotionPredictor::fit(const TrackHistory& history, MotionModel& model) const {
  fitImpl(history, model, true);
}

void MotionPredictor::fitParabolic(const TrackHistory& history, MotionModel& model) const {
  fitImpl(history, model, false);
}

void MotionPredictor::fitImpl(const TrackHistory& h, MotionModel& m, bool allow_linear) const {
  checkHistory(h);
  m = MotionModel();
  m.uncertainty_sigmas = params_.uncertainty_sigmas;
  const int n = static_cast<int>(h.size());
  m.frames = n;
  if (n == 0) return;
  m.t_ref = h.back().stamp;
  m.origin = h.back().position;
  if (n < params_.min_frames) return;  // Kind::None

  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const TrackSample& s : h) mean += s.position.cast<double>();
  mean /= n;
  double spread = 0.0;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const TrackSample& s : h) {
    const Eigen::Vector2d d = s.position.cast<double>() - mean;
    spread = std::max(spread, d.norm());
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov / n);
  if (spread <= params_.static_distance) {
    m.kind = MotionModel::Kind::Static;
    m.origin = mean.cast<float>();
    m.rms_along = std::sqrt(std::max(0.0, eig.eigenvalues()[1]));
    m.rms_across = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
    return;
  }
  // Stopped within the window (a box that came to rest): the last third of the samples
  // barely moves, relative to the static test's speed (static_distance over the window).
  {
    const int recent = std::max(3, n / 3);
    Eigen::Vector2d rmean = Eigen::Vector2d::Zero();
    for (int k = n - recent; k < n; ++k) rmean += h[k].position.cast<double>();
    rmean /= recent;
    double rspread = 0.0;
    for (int k = n - recent; k < n; ++k) rspread = std::max(rspread, (h[k].position.cast<double>() - rmean).norm());
    const double window = h.back().stamp - h.front().stamp;
    const double rwindow = h.back().stamp - h[n - recent].stamp;
    if (recent < n && rspread <= params_.static_distance * rwindow / window) {
      m.kind = MotionModel::Kind::Static;
      m.origin = rmean.cast<float>();
      m.rms_along = m.rms_across = rspread;
      return;
    }
  }
  // Principal axis (total least squares), oriented from the first sample to the last.
  Eigen::Vector2d dir = eig.eigenvectors().col(1);
  if ((h.back().position - h.front().position).cast<double>().dot(dir) < 0.0) dir = -dir;
  m.rms_across = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));

  // Normal-equation sums of the parabola s = A tau^2 + B tau + C; the line's are their
  // lower-right 2x2 block.
  Eigen::Matrix3d H3 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
  double ss = 0.0;
  for (int k = 0; k < n; ++k) {
    const double tau = h[k].stamp - m.t_ref;
    const double sk = (h[k].position.cast<double>() - mean).dot(dir);
    const Eigen::Vector3d x(tau * tau, tau, 1.0);
    H3 += x * x.transpose();
    b3 += x * sk;
    ss += sk * sk;
  }
  Eigen::Matrix3d inv3;
  Eigen::Matrix2d inv2;
  double rss3 = 0.0, rss2 = 0.0;
  const Eigen::Vector3d par = newtonLeastSquares<3>(H3, b3, ss, inv3, rss3);
  const Eigen::Matrix2d H2 = H3.bottomRightCorner<2, 2>();
  const Eigen::Vector2d b2 = b3.tail<2>();
  const Eigen::Vector2d lin = newtonLeastSquares<2>(H2, b2, ss, inv2, rss2);
  const double rms3 = std::sqrt(rss3 / n), rms2 = std::sqrt(rss2 / n);

  // The line, unless the curvature explains significantly more than the noise: an F test
  // of the quadratic term, F = (RSS_line - RSS_parabola) / (RSS_parabola / (n - 3)). A
  // difference below linear_tolerance (RMS, metres) counts as none (noise-free tracks).
  const double gain = std::max(0.0, rss2 - rss3);
  const bool no_gain = gain <= n * double(params_.linear_tolerance) * params_.linear_tolerance;
  const double f = n > 3 && rss3 > 0.0 ? gain / (rss3 / (n - 3)) : std::numeric_limits<double>::infinity();
  const bool linear = !par.allFinite() || (allow_linear && (no_gain || f <= params_.linear_f_threshold));
  double C = 0.0;
  if (linear) {
    m.kind = MotionModel::Kind::Linear;
    m.A = 0.0;
    m.B = lin[0];
    C = lin[1];
    m.rms_along = rms2;
    m.sigma_along = n > 2 ? std::sqrt(rss2 / (n - 2)) : 0.0;
    m.inv_normal.topLeftCorner<2, 2>() = inv2;
  } else {
    m.kind = MotionModel::Kind::Parabolic;
    m.A = par[0];
    m.B = par[1];
    C = par[2];
    m.rms_along = rms3;
    m.sigma_along = n > 3 ? std::sqrt(rss3 / (n - 3)) : 0.0;
    m.inv_normal = inv3;
    // Decelerating (acceleration against the velocity): rest at the turning point. A
    // turning point already in the past means the object stopped: it rests from now.
    if (m.A * m.B < 0.0) m.stop_tau = std::max(0.0, -m.B / (2.0 * m.A));
    else if (m.B < 0.0 && m.A <= 0.0) m.stop_tau = 0.0;  // moving backwards along the fit: at rest
  }
  if (m.kind == MotionModel::Kind::Linear && m.B < 0.0) m.B = 0.0;  // oriented along the motion
  m.direction = dir.cast<float>();
  m.origin = (mean + dir * C).cast<float>();
}

}  // namespace predmap
