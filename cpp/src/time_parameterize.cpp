// Time-parameterization of a joint path along its waypoints (path parameter = index): caps on
// the path rate at every waypoint from the velocity limits and the bend there, a forward and a
// backward pass for the acceleration limits (start and end at rest), then a check of the
// discrete acceleration at every waypoint that lowers caps where it fails.
#include "gco/robot.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gco {

Eigen::VectorXd time_parameterize(const Eigen::MatrixXd& q, const Eigen::VectorXd& velocity_limits,
                                  const Eigen::VectorXd& acceleration_limits,
                                  double velocity_scale) {
  const Eigen::Index n = q.rows(), dof = q.cols();
  if (n < 1) throw std::invalid_argument("time_parameterize: q has no waypoints");
  if (!q.allFinite()) throw std::invalid_argument("time_parameterize: q has a non-finite value");
  if (velocity_limits.size() != dof)
    throw std::invalid_argument("time_parameterize: velocity_limits must have " +
                                std::to_string(dof) + " entries, got " +
                                std::to_string(velocity_limits.size()));
  if (acceleration_limits.size() != dof)
    throw std::invalid_argument("time_parameterize: acceleration_limits must have " +
                                std::to_string(dof) + " entries, got " +
                                std::to_string(acceleration_limits.size()));
  for (Eigen::Index j = 0; j < dof; ++j) {
    if (!(velocity_limits(j) > 0) || std::isnan(velocity_limits(j)))
      throw std::invalid_argument("time_parameterize: velocity limit of joint " +
                                  std::to_string(j) + " must be positive");
    if (!(acceleration_limits(j) > 0) || std::isnan(acceleration_limits(j)))
      throw std::invalid_argument("time_parameterize: acceleration limit of joint " +
                                  std::to_string(j) + " must be positive");
  }
  if (!(velocity_scale > 0 && velocity_scale <= 1))
    throw std::invalid_argument("time_parameterize: velocity_scale must be in (0, 1]");

  const Eigen::ArrayXd vmax = velocity_limits.array() * velocity_scale;
  const Eigen::ArrayXd amax = acceleration_limits.array() * velocity_scale * velocity_scale;
  const Eigen::Index segments = n - 1;
  Eigen::VectorXd t = Eigen::VectorXd::Zero(n);
  if (segments == 0) return t;

  // Path parameter s = waypoint index; sdot[k] is its rate at waypoint k. On segment k the
  // joints move by dq_k per unit s; sdot changes with constant path acceleration, so the
  // segment takes 2 / (sdot_k + sdot_k+1) and its joint velocity is dq_k (sdot_k + sdot_k+1) / 2.
  constexpr double kHuge = 1e9;
  Eigen::MatrixXd dq(segments, dof);
  for (Eigen::Index i = 0; i < segments; ++i) dq.row(i) = q.row(i + 1) - q.row(i);
  Eigen::VectorXd seg_accel(segments);  // path acceleration bound of segment k
  for (Eigen::Index k = 0; k < segments; ++k) {
    const double worst = (dq.row(k).transpose().array().abs() / amax).maxCoeff();
    seg_accel(k) = worst > 0 ? 1.0 / worst : kHuge;
  }
  // Caps at waypoints: velocity on both neighbouring segments, and the corner term (the joint
  // velocity turns by (dq_k − dq_k−1) · sdot over a time ~1/sdot).
  Eigen::VectorXd cap = Eigen::VectorXd::Constant(n, kHuge);
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double left = k >= 1 ? std::abs(dq(k - 1, j)) : 0.0;
      const double right = k < segments ? std::abs(dq(k, j)) : 0.0;
      const double m = std::max(left, right);
      if (m > 0) cap(k) = std::min(cap(k), vmax(j) / m);
      if (k >= 1 && k < segments) {
        const double turn = std::abs(dq(k, j) - dq(k - 1, j));
        if (turn > 0) cap(k) = std::min(cap(k), std::sqrt(amax(j) / turn));
      }
    }
  }
  cap(0) = 0.0;  // start and end at rest
  cap(segments) = 0.0;

  Eigen::VectorXd sdot(n);
  auto times_from = [&](const Eigen::VectorXd& c) {
    sdot = c;
    for (Eigen::Index k = 0; k < segments; ++k)  // speed up no faster than allowed
      sdot(k + 1) = std::min(sdot(k + 1), std::sqrt(sdot(k) * sdot(k) + 2.0 * seg_accel(k)));
    for (Eigen::Index k = segments - 1; k >= 0; --k)  // slow down in time
      sdot(k) = std::min(sdot(k), std::sqrt(sdot(k + 1) * sdot(k + 1) + 2.0 * seg_accel(k)));
    Eigen::VectorXd tt = Eigen::VectorXd::Zero(n);
    for (Eigen::Index k = 0; k < segments; ++k) {
      const double sum = sdot(k) + sdot(k + 1);
      // Both ends at rest (a single segment): accelerate for half of it, brake for the rest.
      const double dt = sum > 0 ? 2.0 / sum : 2.0 / std::sqrt(seg_accel(k));
      tt(k + 1) = tt(k) + dt;
    }
    return tt;
  };
  // The discrete check: velocity change at each waypoint over the half segments next to it,
  // as a fraction of the limit (> 1 violates).
  auto accel_ratio = [&](const Eigen::VectorXd& tt, Eigen::Index k) {
    const double left = k >= 1 ? tt(k) - tt(k - 1) : 0.0;
    const double right = k < segments ? tt(k + 1) - tt(k) : 0.0;
    const double span = 0.5 * (left + right);
    if (span <= 0) return 0.0;
    double worst = 0.0;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double vl = (k >= 1 && left > 0) ? dq(k - 1, j) / left : 0.0;
      const double vr = (k < segments && right > 0) ? dq(k, j) / right : 0.0;
      worst = std::max(worst, std::abs(vr - vl) / (amax(j) * span));
    }
    return worst;
  };
  // The caps are estimates where the path bends: lower them where the check fails, and as the
  // last resort slow everything uniformly (accelerations scale with 1/c²).
  for (int round = 0; round < 60; ++round) {
    t = times_from(cap);
    bool violated = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double r = accel_ratio(t, k);
      if (r > 1.0 + 1e-9) {
        violated = true;
        // Lower the rate actually reached here (lowering an inactive cap would do nothing).
        const double f = (1.0 - 1e-6) / std::sqrt(r);
        for (Eigen::Index i = std::max<Eigen::Index>(0, k - 1); i <= std::min(segments, k + 1); ++i)
          cap(i) = std::min(cap(i), sdot(i) * f);
      }
    }
    if (!violated) return t;
  }
  double worst = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) worst = std::max(worst, accel_ratio(t, k));
  if (worst > 1.0) t *= std::sqrt(worst) * (1.0 + 1e-9);
  return t;
}

}  // namespace gco
