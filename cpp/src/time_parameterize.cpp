// Time-parameterization of a joint path along its waypoints (path parameter = index): caps on
// the path rate at every waypoint by reachability analysis (TOPP-RA's scheme on central
// differences), a forward and a backward pass for the acceleration limits (start and end at
// rest), then a check of the discrete acceleration at every waypoint that lowers caps where it
// fails.
#include "gco/robot.hpp"

#include "bounds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace gco {

namespace {

// Motion (rad) that may pass in no time: below it a step is rounding, not motion.
constexpr double kMotionResolution = 1e-9;

const Eigen::VectorXd& checked(const Eigen::VectorXd& t, const Eigen::MatrixXd& q) {
  if (!t.allFinite()) {
    throw std::invalid_argument("time_parameterize: the times overflow (velocity_scale or the "
                                "limits are too small for this path)");
  }
  // A huge earlier segment (joint values of 1e308 rad) leaves times whose ulp is larger than a
  // later segment's duration: that motion would happen in no time.
  for (Eigen::Index k = 0; k + 1 < q.rows(); ++k) {
    if (t(k + 1) == t(k) && (q.row(k + 1) - q.row(k)).cwiseAbs().maxCoeff() > kMotionResolution) {
      char largest[32];
      std::snprintf(largest, sizeof largest, "%.3g", q.cwiseAbs().maxCoeff());
      throw std::invalid_argument("time_parameterize: segment " + std::to_string(k) +
                                  " moves in no time: the path is too long for double-precision "
                                  "times (joint values up to " + largest + " rad)");
    }
  }
  return t;
}

}  // namespace

Eigen::VectorXd time_parameterize(const Eigen::MatrixXd& q, const Eigen::VectorXd& velocity_limits,
                                  const Eigen::VectorXd& acceleration_limits,
                                  double velocity_scale) {
  const Eigen::Index n = q.rows(), dof = q.cols();
  detail::check_range<Eigen::Index>("time_parameterize", "waypoints (rows of q)", n, 1,
                                    kMaxWaypoints);
  if (dof < 1) throw std::invalid_argument("time_parameterize: q has no joints (0 columns)");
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
  // Caps at waypoints from reachability analysis (the TOPP-RA scheme, Pham & Pham 2018): x = ṡ²
  // at each waypoint, path velocity q' and curvature q'' by central differences, the joint
  // acceleration q' s̈ + q'' ṡ² within its limit, x_{k+1} = x_k + 2 s̈_k. A backward pass finds
  // the largest x from which the end can still be reached at rest, a forward pass the fastest
  // profile within it. The checks below keep the result within the limits of our discrete
  // model (constant velocity between waypoints) where the two differ.
  Eigen::MatrixXd d1(n, dof), d2 = Eigen::MatrixXd::Zero(n, dof);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index a = std::max<Eigen::Index>(k - 1, 0), b = std::min(k + 1, segments);
    d1.row(k) = (q.row(b) - q.row(a)) / static_cast<double>(b - a);
    if (k >= 1 && k < segments) d2.row(k) = q.row(k + 1) - 2.0 * q.row(k) + q.row(k - 1);
  }
  Eigen::VectorXd xvel = Eigen::VectorXd::Constant(n, kHuge);  // velocity limit on x
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double m = std::max({std::abs(d1(k, j)), k >= 1 ? std::abs(dq(k - 1, j)) : 0.0,
                                 k < segments ? std::abs(dq(k, j)) : 0.0});
      if (m > 0) xvel(k) = std::min(xvel(k), (vmax(j) / m) * (vmax(j) / m));
    }
  // The interval of path accelerations u allowed at waypoint k with x = ṡ² there.
  auto u_range = [&](Eigen::Index k, double x, double& lo, double& hi) {
    lo = -kHuge;
    hi = kHuge;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double a = d1(k, j), c = d2(k, j) * x;
      if (std::abs(a) < 1e-15) {
        if (std::abs(c) > amax(j)) lo = kHuge;  // infeasible whatever u
        continue;
      }
      double l = (-amax(j) - c) / a, h = (amax(j) - c) / a;
      if (l > h) std::swap(l, h);
      lo = std::max(lo, l);
      hi = std::min(hi, h);
    }
  };
  Eigen::VectorXd xmax(n), sdot(n);
  auto profile = [&]() {
    xmax(segments) = 0.0;  // controllable: the end is reachable at rest from any x <= xmax
    for (Eigen::Index k = segments - 1; k >= 0; --k) {
      // feasible x form an interval [0, x*] (lo is convex and hi concave in x): bisect
      auto feasible = [&](double x) {
        double lo, hi;
        u_range(k, x, lo, hi);
        lo = std::max(lo, -x / 2.0);                 // x_{k+1} >= 0
        hi = std::min(hi, (xmax(k + 1) - x) / 2.0);  // x_{k+1} within the next set
        return lo <= hi + 1e-12;
      };
      double good = 0.0, bad = xvel(k);
      if (feasible(bad)) {
        good = bad;
      } else {
        for (int it = 0; it < 60 && bad - good > 1e-12 * std::max(1.0, bad); ++it) {
          const double mid = 0.5 * (good + bad);
          (feasible(mid) ? good : bad) = mid;
        }
      }
      xmax(k) = good;
    }
    double x = 0.0;  // start at rest
    for (Eigen::Index k = 0; k < n; ++k) {
      x = std::min(x, xmax(k));
      sdot(k) = std::sqrt(std::max(0.0, x));
      if (k == segments) break;
      double lo, hi;
      u_range(k, x, lo, hi);
      x = std::min(x + 2.0 * std::max(hi, 0.0), xmax(k + 1));
    }
    sdot(0) = 0.0;  // start and end at rest
    sdot(segments) = 0.0;
  };
  // Constant path acceleration on each segment: it takes 2 / (sdot_k + sdot_k+1).
  auto times_from = [&]() {
    Eigen::VectorXd tt = Eigen::VectorXd::Zero(n);
    for (Eigen::Index k = 0; k < segments; ++k) {
      const double sum = sdot(k) + sdot(k + 1);
      // Both ends at rest (a single segment): accelerate for half of it, brake for the rest.
      // The velocity bound too: no cap acts on a segment between two rests (found by fuzzing).
      const double dt = sum > 0 ? 2.0 / sum
                                : std::max(2.0 / std::sqrt(seg_accel(k)),
                                           (dq.row(k).transpose().array().abs() / vmax).maxCoeff());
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
  // Central differences and our segments differ slightly where the path bends: lower the
  // velocity bound where the check fails and re-plan the profile; as the last resort slow
  // everything uniformly (accelerations scale with 1/c²).
  for (int round = 0; round < 60; ++round) {
    profile();
    t = times_from();
    bool violated = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double r = accel_ratio(t, k);
      if (r > 1.0 + 1e-9) {
        violated = true;
        // Lower the rate actually reached here (lowering an inactive bound would do nothing).
        const double f = (1.0 - 1e-6) / std::sqrt(r);
        for (Eigen::Index i = std::max<Eigen::Index>(0, k - 1); i <= std::min(segments, k + 1); ++i)
          xvel(i) = std::min(xvel(i), sdot(i) * sdot(i) * f * f);
      }
    }
    if (!violated) return checked(t, q);
  }
  double worst = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) worst = std::max(worst, accel_ratio(t, k));
  if (worst > 1.0) t *= std::sqrt(worst) * (1.0 + 1e-9);
  return checked(t, q);
}

Trajectory timed_trajectory(const Eigen::MatrixXd& q, const Eigen::VectorXd& velocity_limits,
                            const Eigen::VectorXd& acceleration_limits, double velocity_scale) {
  Trajectory tr;
  tr.time = time_parameterize(q, velocity_limits, acceleration_limits, velocity_scale);
  tr.positions = q;
  const Eigen::Index n = q.rows(), dof = q.cols();
  tr.velocities = Eigen::MatrixXd::Zero(n, dof);
  tr.accelerations = Eigen::MatrixXd::Zero(n, dof);
  // Constant velocity on each segment (a zero-length step holds still).
  Eigen::MatrixXd seg = Eigen::MatrixXd::Zero(std::max<Eigen::Index>(n - 1, 0), dof);
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const double dt = tr.time(k + 1) - tr.time(k);
    if (dt > 0) seg.row(k) = (q.row(k + 1) - q.row(k)) / dt;
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    const double left = k >= 1 ? tr.time(k) - tr.time(k - 1) : 0.0;
    const double right = k + 1 < n ? tr.time(k + 1) - tr.time(k) : 0.0;
    const Eigen::RowVectorXd vl = k >= 1 ? Eigen::RowVectorXd(seg.row(k - 1))
                                         : Eigen::RowVectorXd::Zero(dof);
    const Eigen::RowVectorXd vr = k + 1 < n ? Eigen::RowVectorXd(seg.row(k))
                                            : Eigen::RowVectorXd::Zero(dof);
    // Start and end at rest: the velocity there is zero, not the first segment's.
    if (k > 0 && k + 1 < n && left + right > 0)
      tr.velocities.row(k) = (right * vl + left * vr) / (left + right);
    const double span = 0.5 * (left + right);
    if (span > 0) tr.accelerations.row(k) = (vr - vl) / span;
  }
  return tr;
}

RateCheck check_rates(const Eigen::VectorXd& time, const Eigen::MatrixXd& positions,
                      const Eigen::MatrixXd& velocities, const Eigen::MatrixXd& accelerations,
                      const Eigen::VectorXd& velocity_limits,
                      const Eigen::VectorXd& acceleration_limits, double tolerance) {
  const Eigen::Index n = positions.rows(), dof = positions.cols();
  if (n < 2 || time.size() != n || velocities.rows() != n || velocities.cols() != dof ||
      accelerations.rows() != n || accelerations.cols() != dof || velocity_limits.size() != dof ||
      acceleration_limits.size() != dof) {
    throw std::invalid_argument("check_rates: time (N), positions, velocities, accelerations "
                                "(N x dof, N >= 2) and limits (dof) must agree in size");
  }
  if (!(std::isfinite(tolerance) && tolerance >= 0)) {
    throw std::invalid_argument("check_rates: tolerance must be finite and >= 0");
  }
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (!(time[k + 1] > time[k])) throw std::invalid_argument("check_rates: time must strictly increase");
  }
  RateCheck r;
  auto found = [&](RateCheck::Kind kind, Eigen::Index k, Eigen::Index j, double got, double want) {
    r = RateCheck{kind, k, j, got, want};
    return r;
  };
  const Eigen::ArrayXd vmax = velocity_limits.array(), amax = acceleration_limits.array();
  auto seg = [&](Eigen::Index k, Eigen::Index j) {  // segment k's velocity
    return (positions(k + 1, j) - positions(k, j)) / (time[k + 1] - time[k]);
  };
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    for (Eigen::Index j = 0; j < dof; ++j) {
      if (std::abs(seg(k, j)) > vmax[j] * (1 + tolerance))
        return found(RateCheck::Kind::SegmentVelocity, k, j, seg(k, j), vmax[j]);
    }
  }
  // velocities then accelerations, each against the rule and then the limit
  for (int pass = 0; pass < 2; ++pass) {
    const bool vel = pass == 0;
    const Eigen::MatrixXd& got = vel ? velocities : accelerations;
    const Eigen::ArrayXd& lim = vel ? vmax : amax;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double h0 = k > 0 ? time[k] - time[k - 1] : 0.0;
      const double h1 = k + 1 < n ? time[k + 1] - time[k] : 0.0;
      for (Eigen::Index j = 0; j < dof; ++j) {
        const double before = k > 0 ? seg(k - 1, j) : 0.0, after = k + 1 < n ? seg(k, j) : 0.0;
        const double want = vel ? (k == 0 || k + 1 == n ? 0.0 : (h1 * before + h0 * after) / (h0 + h1))
                                : (after - before) / (0.5 * (h0 + h1));
        if (std::abs(got(k, j) - want) > tolerance * lim[j])
          return found(vel ? RateCheck::Kind::Velocity : RateCheck::Kind::Acceleration, k, j,
                       got(k, j), want);
        if (std::abs(got(k, j)) > lim[j] * (1 + tolerance))
          return found(vel ? RateCheck::Kind::VelocityLimit : RateCheck::Kind::AccelerationLimit,
                       k, j, got(k, j), lim[j]);
      }
    }
  }
  return r;
}

}  // namespace gco
