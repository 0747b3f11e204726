// Time-parameterization of a joint path: the slowest joint sets each segment's duration, then a
// forward and a backward pass lower segment rates until the velocity change at every waypoint
// is within the acceleration limits (start and end at rest).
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

  // Work with segment rates r = 1/duration: joint velocity on segment i is dq_i · r_i. The
  // velocity cap bounds every r_i; a standing-still segment gets a huge (finite) rate.
  Eigen::MatrixXd dq(segments, dof);
  Eigen::VectorXd rate(segments);
  for (Eigen::Index i = 0; i < segments; ++i) {
    dq.row(i) = q.row(i + 1) - q.row(i);
    const double slowest = (dq.row(i).transpose().array().abs() / vmax).maxCoeff();
    rate(i) = slowest > 0 ? 1.0 / slowest : 1e9;
  }
  // Acceleration at waypoint k (between segments k−1 and k, at rest outside the path): the
  // velocity change over the two half segments next to it.
  auto feasible = [&](Eigen::Index k, double r_left, double r_right) {
    double span = 0.0;
    if (k >= 1) span += 0.5 / r_left;
    if (k < segments) span += 0.5 / r_right;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double v_left = k >= 1 ? dq(k - 1, j) * r_left : 0.0;
      const double v_right = k < segments ? dq(k, j) * r_right : 0.0;
      if (std::abs(v_right - v_left) > amax(j) * span * (1.0 + 1e-12)) return false;
    }
    return true;
  };
  // Largest rate in (0, hi] that keeps `ok` true; a tiny rate always does (the span grows).
  auto largest = [](double hi, auto&& ok) {
    if (ok(hi)) return hi;
    double lo = 0.0;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= 0.0) break;
      (ok(mid) ? lo : hi) = mid;
    }
    return lo;
  };
  // Forward: speed up from rest no faster than allowed. Backward: slow down in time for the
  // next segment and for the final stop. The backward pass only lowers rates, and each
  // waypoint is settled by lowering its left segment, so every waypoint holds at the end.
  for (Eigen::Index k = 0; k < segments; ++k) {
    const double left = k >= 1 ? rate(k - 1) : 0.0;
    rate(k) = largest(rate(k), [&](double r) { return feasible(k, left, r); });
  }
  {
    const double last = rate(segments - 1);
    rate(segments - 1) = largest(last, [&](double r) { return feasible(segments, r, 0.0); });
  }
  for (Eigen::Index k = segments - 1; k >= 1; --k) {
    const double right = rate(k);
    rate(k - 1) = largest(rate(k - 1), [&](double r) { return feasible(k, r, right); });
  }
  for (Eigen::Index i = 0; i < segments; ++i) {
    if (!(rate(i) > 0)) throw std::runtime_error("time_parameterize: no feasible timing found");
  }
  for (Eigen::Index i = 0; i < segments; ++i) t(i + 1) = t(i) + 1.0 / rate(i);
  return t;
}

}  // namespace gco
