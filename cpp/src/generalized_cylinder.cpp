#include "gco/generalized_cylinder.hpp"

#include "bounds.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace gco {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kTinyLength = 1e-12;  // metres: shorter axis steps give no tangent
constexpr double kAngleMerge = 1e-9;   // radians: knots closer than this are one knot

// Coordinates beyond this are no worksite, and their squares would lose all precision or
// overflow; rejecting them keeps every query finite.
constexpr double kMaxCoordinate = 1e6;  // metres

void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& a, const std::string& what) {
  if (!a.allFinite()) throw std::invalid_argument(what + " has a non-finite value");
}

void check_point(const Eigen::Ref<const Eigen::MatrixXd>& a, const std::string& what) {
  check_finite(a, what);
  if (a.size() > 0 && a.cwiseAbs().maxCoeff() > kMaxCoordinate) {
    throw std::invalid_argument(what + " has a coordinate beyond 1e6 m");
  }
}

// Periodic cubic spline second derivatives for knots θ (strictly increasing, period 2π) and
// values ρ: the cyclic tridiagonal system, solved densely in place (k is the demo count, small;
// the matrix is strictly diagonally dominant, so elimination without pivoting is stable).
void periodic_spline(int k, const double* theta, const double* rho, double* second,
                     std::vector<double>& a, std::vector<double>& b) {
  auto h = [&](int i) {
    return i + 1 < k ? theta[i + 1] - theta[i] : theta[0] + kTwoPi - theta[k - 1];
  };
  std::fill(a.begin(), a.begin() + k * k, 0.0);
  for (int i = 0; i < k; ++i) {
    const int prev = (i + k - 1) % k, next = (i + 1) % k;
    const double hp = h(prev), hi = h(i);
    a[i * k + prev] += hp;
    a[i * k + i] += 2.0 * (hp + hi);
    a[i * k + next] += hi;
    b[i] = 6.0 * ((rho[next] - rho[i]) / hi - (rho[i] - rho[prev]) / hp);
  }
  for (int c = 0; c < k; ++c) {
    for (int r = c + 1; r < k; ++r) {
      const double f = a[r * k + c] / a[c * k + c];
      if (f == 0.0) continue;
      for (int j = c; j < k; ++j) a[r * k + j] -= f * a[c * k + j];
      b[r] -= f * b[c];
    }
  }
  for (int r = k - 1; r >= 0; --r) {
    double v = b[r];
    for (int j = r + 1; j < k; ++j) v -= a[r * k + j] * second[j];
    second[r] = v / a[r * k + r];
  }
}

// Knot slopes of the C² periodic spline from its second derivatives (stored in `slope` on
// entry, replaced in place), so that every section is evaluated in one Hermite form.
void slopes_from_second(int k, const double* theta, const double* rho, double* slope) {
  double first_second = slope[0];
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    const double h = i + 1 < k ? theta[i + 1] - theta[i] : theta[0] + kTwoPi - theta[k - 1];
    const double mj = j == 0 ? first_second : slope[j];
    slope[i] = (rho[j] - rho[i]) / h - h * (2.0 * slope[i] + mj) / 6.0;
  }
}

// Fritsch–Carlson slopes, periodic: the Hermite cubic then stays between its knot values on
// every interval (no overshoot, so ρ stays positive and the curve star-shaped).
void monotone_slopes(int k, const double* theta, const double* rho, double* slope) {
  auto h = [&](int i) {
    return i + 1 < k ? theta[i + 1] - theta[i] : theta[0] + kTwoPi - theta[k - 1];
  };
  for (int i = 0; i < k; ++i) {
    const int prev = (i + k - 1) % k, next = (i + 1) % k;
    const double hp = h(prev), hi = h(i);
    const double dp = (rho[i] - rho[prev]) / hp, dn = (rho[next] - rho[i]) / hi;
    if (dp * dn <= 0.0) {
      slope[i] = 0.0;
    } else {
      const double w1 = 2.0 * hi + hp, w2 = hi + 2.0 * hp;
      slope[i] = (w1 + w2) / (w1 / dp + w2 / dn);
    }
  }
}

// Evaluates the periodic Hermite cubic (knots θ, values ρ, slopes) at φ.
double spline_eval(int k, const double* theta, const double* rho, const double* slope,
                   double phi) {
  double x = phi - theta[0];
  x -= kTwoPi * std::floor(x / kTwoPi);
  x += theta[0];
  int i = static_cast<int>(std::upper_bound(theta, theta + k, x) - theta) - 1;
  if (i < 0) i = 0;
  const int j = (i + 1) % k;
  const double t1 = i + 1 < k ? theta[i + 1] : theta[0] + kTwoPi;
  const double h = t1 - theta[i];
  const double t = std::clamp((x - theta[i]) / h, 0.0, 1.0);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * rho[i] + (t3 - 2 * t2 + t) * h * slope[i] +
         (-2 * t3 + 3 * t2) * rho[j] + (t3 - t2) * h * slope[j];
}

// True when the interpolant strays far outside its knot values on some interval: the C²
// spline does this when two knots nearly share an angle but differ in radius.
bool overshoots(int k, const double* theta, const double* rho, const double* slope) {
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    const double t1 = i + 1 < k ? theta[i + 1] : theta[0] + kTwoPi;
    const double lo = std::min(rho[i], rho[j]), hi = std::max(rho[i], rho[j]);
    for (int q = 1; q < 8; ++q) {
      const double v = spline_eval(k, theta, rho, slope, theta[i] + (t1 - theta[i]) * q / 8.0);
      if (v > 1.25 * hi || v < 0.5 * lo) return true;
    }
  }
  return false;
}

}  // namespace

GeneralizedCylinder GeneralizedCylinder::encode(const AlignedSet& aligned,
                                                const CylinderOptions& options) {
  const std::size_t m = aligned.positions.size();
  if (m < 3) {
    throw std::invalid_argument(
        "GeneralizedCylinder needs at least 3 demonstrations for a closed cross-section spline, "
        "got " + std::to_string(m));
  }
  detail::check_range<std::size_t>("GeneralizedCylinder.encode", "demonstrations", m, 3,
                                   kMaxDemonstrations);
  options.check();
  const Eigen::Index n = aligned.positions.front().rows();
  if (n < 2) throw std::invalid_argument("aligned demonstrations need at least 2 samples, got " +
                                         std::to_string(n));
  for (std::size_t i = 0; i < m; ++i) {
    if (aligned.positions[i].rows() != n) {
      throw std::invalid_argument("aligned positions[" + std::to_string(i) + "] has " +
                                  std::to_string(aligned.positions[i].rows()) +
                                  " samples, expected " + std::to_string(n));
    }
    check_point(aligned.positions[i], "aligned positions[" + std::to_string(i) + "]");
  }
  if (!aligned.orientations.empty()) {
    if (aligned.orientations.size() != m) {
      throw std::invalid_argument("aligned set has " + std::to_string(m) + " position sets but " +
                                  std::to_string(aligned.orientations.size()) +
                                  " orientation sets");
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (aligned.orientations[i].rows() != n) {
        throw std::invalid_argument("aligned orientations[" + std::to_string(i) + "] has " +
                                    std::to_string(aligned.orientations[i].rows()) +
                                    " samples, expected " + std::to_string(n));
      }
      check_finite(aligned.orientations[i], "aligned orientations[" + std::to_string(i) + "]");
    }
  }

  GeneralizedCylinder gc;
  gc.aligned_ = aligned;
  gc.options_ = options;
  const double minr = options.minimum_radius;

  // Eq. 2: Γ(s) = mean of the aligned positions.
  gc.axis_ = Positions::Zero(n, 3);
  for (const auto& p : aligned.positions) gc.axis_ += p;
  gc.axis_ /= static_cast<double>(m);
  const Positions& G = gc.axis_;

  // Tangents by central chords reaching at least tangent_span from Γ(s) on each side (the
  // nearest such samples; the ends use what there is). Aligned demonstration data hover in
  // place while the tile tilts: there consecutive axis steps are noise, and plain central
  // differences would spin the section planes. Pointers only move forward: O(n).
  Positions T(n, 3);
  std::vector<char> valid(static_cast<std::size_t>(n), 0);
  Eigen::Index first_valid = -1;
  const double span2 = options.tangent_span * options.tangent_span;
  Eigen::Index lo = 0, hi = 0;
  for (Eigen::Index s = 0; s < n; ++s) {
    // lo: the last sample before s at chord >= span (or the first sample).
    while (lo + 1 < s && (G.row(lo + 1) - G.row(s)).squaredNorm() >= span2) ++lo;
    const Eigen::Index b = s == 0 ? 0 : lo;
    // hi: the first sample after s at chord >= span (or the last sample).
    hi = std::max(hi, std::min(s + 1, n - 1));
    while (hi + 1 < n && (G.row(hi) - G.row(s)).squaredNorm() < span2) ++hi;
    const Eigen::Vector3d d = (G.row(hi) - G.row(b)).transpose();
    const double len = d.norm();
    if (len > kTinyLength) {
      T.row(s) = (d / len).transpose();
      valid[static_cast<std::size_t>(s)] = 1;
      if (first_valid < 0) first_valid = s;
    }
  }
  if (first_valid < 0) {
    T.rowwise() = Eigen::RowVector3d::UnitZ();  // the axis is one point: any plane will do
  } else {
    for (Eigen::Index s = 0; s < first_valid; ++s) T.row(s) = T.row(first_valid);
    for (Eigen::Index s = first_valid + 1; s < n; ++s) {
      if (!valid[static_cast<std::size_t>(s)]) T.row(s) = T.row(s - 1);
    }
  }

  // Rotation-minimizing frames by double reflection (Wang, Jüttler, Zheng, Liu 2008). The first
  // reflection uses the chord Γ(s) − Γ(s−1) when it agrees with the tangents (within ~25° of
  // their bisector); a noise-dominated chord would add a random twist about the tangent, so
  // there the bisector t(s−1) + t(s) is used, with which the two reflections are exactly the
  // minimal rotation from t(s−1) to t(s).
  gc.frames_.resize(n, 9);
  {
    const Eigen::Vector3d t0 = T.row(0).transpose();
    Eigen::Index axis_id = 0;
    t0.cwiseAbs().minCoeff(&axis_id);
    Eigen::Vector3d r = Eigen::Vector3d::Unit(axis_id);
    r = (r - r.dot(t0) * t0).normalized();
    for (Eigen::Index s = 0; s < n; ++s) {
      const Eigen::Vector3d t = T.row(s).transpose();
      if (s > 0) {
        const Eigen::Vector3d tp = T.row(s - 1).transpose();
        const Eigen::Vector3d chord = (G.row(s) - G.row(s - 1)).transpose();
        const Eigen::Vector3d bisector = tp + t;
        Eigen::Vector3d v1 = bisector;
        const double cn = chord.norm(), bn = bisector.norm();
        if (cn > kTinyLength && (bn < 1e-9 || chord.dot(bisector) > 0.9 * cn * bn)) v1 = chord;
        const double c1 = v1.squaredNorm();
        Eigen::Vector3d rl = r, tl = tp;
        if (c1 > kTinyLength * kTinyLength) {
          rl = r - (2.0 / c1) * v1.dot(r) * v1;
          tl = tp - (2.0 / c1) * v1.dot(tp) * v1;
        }
        const Eigen::Vector3d v2 = t - tl;
        const double c2 = v2.squaredNorm();
        r = c2 > 1e-30 ? Eigen::Vector3d(rl - (2.0 / c2) * v2.dot(rl) * v2) : rl;
      }
      r = r - r.dot(t) * t;  // keep exactly orthonormal against round-off drift
      const double rn = r.norm();
      if (rn < 1e-9) {  // cannot happen for unit tangents; guard anyway
        Eigen::Index id = 0;
        t.cwiseAbs().minCoeff(&id);
        r = Eigen::Vector3d::Unit(id);
        r = r - r.dot(t) * t;
      }
      r.normalize();
      const Eigen::Vector3d xi = t.cross(r);
      gc.frames_.row(s) << t.transpose(), r.transpose(), xi.transpose();
    }
  }

  // Cross sections.
  const int mm = static_cast<int>(m);
  gc.stride_ = static_cast<Eigen::Index>(m);
  gc.knots_.assign(static_cast<std::size_t>(n), 0);
  gc.theta_ = Eigen::VectorXd::Zero(n * gc.stride_);
  gc.rho_ = Eigen::VectorXd::Zero(n * gc.stride_);
  gc.second_ = Eigen::VectorXd::Zero(n * gc.stride_);
  gc.whitening_.resize(n, 4);
  gc.area_.resize(n);
  std::vector<double> ang(m), rad(m), a(m * m), b(m);
  std::vector<int> order(m);
  const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                        0.8611363115940526};
  const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                        0.3478548451374538};
  for (Eigen::Index s = 0; s < n; ++s) {
    const Eigen::Vector3d nu = gc.frames_.row(s).segment<3>(3).transpose();
    const Eigen::Vector3d xi = gc.frames_.row(s).segment<3>(6).transpose();
    const Eigen::Vector3d g = G.row(s).transpose();
    double cxx = 0, cxy = 0, cyy = 0;
    for (int i = 0; i < mm; ++i) {
      const Eigen::Vector3d d = aligned.positions[static_cast<std::size_t>(i)].row(s).transpose() - g;
      const double x = d.dot(nu), y = d.dot(xi);
      ang[i] = x;
      rad[i] = y;  // hold (x, y) until whitened
      cxx += x * x;
      cxy += x * y;
      cyy += y * y;
    }
    cxx /= mm;
    cxy /= mm;
    cyy /= mm;
    // Closed-form 2×2 eigen decomposition of the points' covariance.
    const double mean = 0.5 * (cxx + cyy);
    const double dev = std::hypot(0.5 * (cxx - cyy), cxy);
    const double s1 = std::sqrt(std::max(mean + dev, 0.0));
    const double s2raw = std::sqrt(std::max(mean - dev, 0.0));
    const double alpha = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    const double s2 = std::max({s2raw, minr, 1e-6 * s1});
    gc.whitening_.row(s) << ca, sa, s1, s2;
    int k = 0;
    if (s1 >= minr) {
      double* th = gc.theta_.data() + s * gc.stride_;
      double* rh = gc.rho_.data() + s * gc.stride_;
      for (int i = 0; i < mm; ++i) {
        const double wx = (ca * ang[i] + sa * rad[i]) / s1;
        const double wy = (-sa * ang[i] + ca * rad[i]) / s2;
        ang[i] = std::atan2(wy, wx);
        rad[i] = std::hypot(wx, wy);
      }
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](int l, int r) { return ang[l] < ang[r]; });
      for (int oi = 0; oi < mm; ++oi) {
        const int i = order[oi];
        if (rad[i] < 1e-9) continue;  // a point on Γ has no direction
        if (k > 0 && ang[i] - th[k - 1] < kAngleMerge) {
          rh[k - 1] = std::max(rh[k - 1], rad[i]);  // keep the outer one: contain both
          continue;
        }
        th[k] = ang[i];
        rh[k] = rad[i];
        ++k;
      }
      if (k > 1 && th[0] + kTwoPi - th[k - 1] < kAngleMerge) {
        rh[0] = std::max(rh[0], rh[k - 1]);
        --k;
      }
      // The points must surround Γ: a gap of π or more means they are collinear with it.
      double gap = k > 0 ? th[0] + kTwoPi - th[k - 1] : kTwoPi;
      for (int i = 0; i + 1 < k; ++i) gap = std::max(gap, th[i + 1] - th[i]);
      if (k < 3 || gap >= kPi - 1e-9) k = 0;
      if (k > 0) {
        double* sl = gc.second_.data() + s * gc.stride_;
        periodic_spline(k, th, rh, sl, a, b);
        slopes_from_second(k, th, rh, sl);
        // Fallback: where the C² spline overshoots (nearly coincident angles with different
        // radii), the shape-preserving C¹ periodic Hermite interpolant through the same points.
        if (overshoots(k, th, rh, sl)) monotone_slopes(k, th, rh, sl);
      }
    }
    gc.knots_[static_cast<std::size_t>(s)] = k;
    if (k == 0) {
      gc.area_(s) = kPi * minr * minr;
    } else {
      const double* th = gc.theta_.data() + s * gc.stride_;
      const double* rh = gc.rho_.data() + s * gc.stride_;
      const double* se = gc.second_.data() + s * gc.stride_;
      double integral = 0.0;
      for (int i = 0; i < k; ++i) {
        const double t0 = th[i], t1 = i + 1 < k ? th[i + 1] : th[0] + kTwoPi;
        const double half = 0.5 * (t1 - t0), mid = 0.5 * (t1 + t0);
        for (int q = 0; q < 4; ++q) {
          const double r = std::max(spline_eval(k, th, rh, se, mid + half * gx[q]), 0.0);
          integral += gw[q] * half * r * r;
        }
      }
      // Eq. 6 in polar form, ½∫ρ² dφ (ρ² is degree 6 per interval, so 4-point Gauss–Legendre
      // is exact), mapped back from whitened coordinates by det = σ1σ2.
      gc.area_(s) = std::max(0.5 * integral * s1 * s2, kPi * minr * minr);
    }
  }
  return gc;
}

void GeneralizedCylinder::check_section(Eigen::Index s) const {
  if (s < 0 || s >= sections()) {
    throw std::invalid_argument("section " + std::to_string(s) + " out of range [0, " +
                                std::to_string(sections()) + ")");
  }
}

Eigen::Matrix3d GeneralizedCylinder::frame(Eigen::Index s) const {
  check_section(s);
  Eigen::Matrix3d f;
  f.col(0) = frames_.row(s).segment<3>(0).transpose();
  f.col(1) = frames_.row(s).segment<3>(3).transpose();
  f.col(2) = frames_.row(s).segment<3>(6).transpose();
  return f;
}

bool GeneralizedCylinder::degenerate(Eigen::Index s) const {
  check_section(s);
  return knots_[static_cast<std::size_t>(s)] == 0;
}

double GeneralizedCylinder::spline_radius(Eigen::Index s, double phi) const {
  const int k = knots_[static_cast<std::size_t>(s)];
  return spline_eval(k, theta_.data() + s * stride_, rho_.data() + s * stride_,
                     second_.data() + s * stride_, phi);
}

double GeneralizedCylinder::boundary_radius(Eigen::Index s, double angle) const {
  check_section(s);
  if (!std::isfinite(angle)) throw std::invalid_argument("angle must be finite");
  return radius_towards(s, std::cos(angle), std::sin(angle));
}

double GeneralizedCylinder::radius_towards(Eigen::Index s, double dx, double dy) const {
  const double minr = options_.minimum_radius;
  if (knots_[static_cast<std::size_t>(s)] == 0) return minr;
  const double ca = whitening_(s, 0), sa = whitening_(s, 1);
  const double wx = (ca * dx + sa * dy) / whitening_(s, 2);
  const double wy = (-sa * dx + ca * dy) / whitening_(s, 3);
  const double rho = std::max(spline_radius(s, std::atan2(wy, wx)), 0.0);
  return std::max(rho / std::hypot(wx, wy), minr);
}

Eigen::Vector3d GeneralizedCylinder::boundary_point(Eigen::Index s, double angle) const {
  check_section(s);
  if (!std::isfinite(angle)) throw std::invalid_argument("angle must be finite");
  return point_towards(s, std::cos(angle), std::sin(angle));
}

Eigen::Vector3d GeneralizedCylinder::point_towards(Eigen::Index s, double dx, double dy) const {
  const double r = radius_towards(s, dx, dy);
  return axis_.row(s).transpose() +
         r * (dx * frames_.row(s).segment<3>(3).transpose() +
              dy * frames_.row(s).segment<3>(6).transpose());
}

double GeneralizedCylinder::area(Eigen::Index s) const {
  check_section(s);
  return area_(s);
}

Eigen::Vector2d GeneralizedCylinder::local(Eigen::Index s, const Eigen::Vector3d& p) const {
  check_section(s);
  check_point(p, "point");
  const Eigen::Vector3d d = p - axis_.row(s).transpose();
  return {d.dot(frames_.row(s).segment<3>(3).transpose()),
          d.dot(frames_.row(s).segment<3>(6).transpose())};
}

Eigen::Index GeneralizedCylinder::nearest_section(const Eigen::Vector3d& p) const {
  check_point(p, "point");
  const Eigen::Index n = sections();
  auto offset = [&](Eigen::Index i) {
    return frames_.row(i).segment<3>(0).dot(p.transpose() - axis_.row(i));
  };
  // Start at the nearest axis sample, then walk along the axis to where the signed plane
  // offset changes sign: far off the axis (radius >> axis spacing) the nearest sample can be
  // several sections away from the plane p lies on.
  Eigen::Index s = 0;
  (axis_.rowwise() - p.transpose()).rowwise().squaredNorm().minCoeff(&s);
  double d = offset(s);
  if (d > 0.0) {
    while (s + 1 < n) {
      const double e = offset(s + 1);
      if (e <= 0.0) {
        if (-e < d) ++s;
        break;
      }
      ++s;
      d = e;
    }
  } else if (d < 0.0) {
    while (s > 0) {
      const double e = offset(s - 1);
      if (e >= 0.0) {
        if (e < -d) --s;
        break;
      }
      --s;
      d = e;
    }
  }
  return s;
}

std::optional<Eigen::Index> GeneralizedCylinder::section_of(const Eigen::Vector3d& p) const {
  check_point(p, "point");
  const Eigen::Index n = sections();
  // Every section whose slab holds p is a candidate: within half an axis step of its plane
  // (a noisy axis tilts neighbouring planes so that they cross inside the tube), or between
  // the planes of its two neighbours (a bent axis widens the slab on the outside of the bend).
  // Of the candidates whose curve contains p's projection, the one with p nearest its plane.
  const double tol = 1e-9;
  std::optional<Eigen::Index> best;
  double best_offset = 0.0;
  double prev_offset = 0.0, here = frames_.row(0).segment<3>(0).dot(p.transpose() - axis_.row(0));
  for (Eigen::Index s = 0; s < n; ++s) {
    const double next_offset =
        s + 1 < n ? frames_.row(s + 1).segment<3>(0).dot(p.transpose() - axis_.row(s + 1)) : 0.0;
    double step = 0.0;
    if (s > 0) step = std::max(step, (axis_.row(s) - axis_.row(s - 1)).norm());
    if (s + 1 < n) step = std::max(step, (axis_.row(s + 1) - axis_.row(s)).norm());
    const bool near_plane = std::abs(here) <= 0.5 * step + tol;
    const bool bracketed = s > 0 && s + 1 < n && prev_offset >= -tol && next_offset <= tol;
    if ((near_plane || bracketed) && (!best || std::abs(here) < best_offset)) {
      const Eigen::Vector2d xy = local(s, p);
      const double r = xy.norm();
      if (r <= 1e-15 || r <= boundary_radius(s, std::atan2(xy.y(), xy.x())) * (1.0 + 1e-12)) {
        best = s;
        best_offset = std::abs(here);
      }
    }
    prev_offset = here;
    here = next_offset;
  }
  return best;
}

Eigen::Vector3d GeneralizedCylinder::sample(Eigen::Index s, std::uint64_t seed) const {
  check_section(s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d g = axis_.row(s).transpose();
  const Eigen::Vector3d nu = frames_.row(s).segment<3>(3).transpose();
  const Eigen::Vector3d xi = frames_.row(s).segment<3>(6).transpose();
  if (knots_[static_cast<std::size_t>(s)] == 0) {
    const double r = options_.minimum_radius * std::sqrt(unit(rng));
    const double t = kTwoPi * unit(rng);
    return g + r * (std::cos(t) * nu + std::sin(t) * xi);
  }
  // Rejection from a box around the curve: uniform in area, the curve being star-shaped.
  double rmax = 0.0;
  const int N = std::max(options_.boundary_samples, 64);
  for (int j = 0; j < N; ++j) rmax = std::max(rmax, boundary_radius(s, kTwoPi * j / N));
  rmax *= 1.1;  // the spline can bulge a little between samples
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const double x = rmax * (2.0 * unit(rng) - 1.0), y = rmax * (2.0 * unit(rng) - 1.0);
    const double r = std::hypot(x, y);
    if (r <= 1e-15 || r <= boundary_radius(s, std::atan2(y, x))) return g + x * nu + y * xi;
  }
  return g;  // unreachable in practice (acceptance is the area ratio, far above 1e-5)
}

Positions GeneralizedCylinder::mesh(int boundary_samples) const {
  return mesh(boundary_samples, 0, sections());
}

double GeneralizedCylinder::radius_bound(Eigen::Index s) const {
  check_section(s);
  const double minr = options_.minimum_radius;
  const int k = knots_[static_cast<std::size_t>(s)];
  if (k == 0) return minr;
  const double* theta = theta_.data() + s * stride_;
  const double* rho = rho_.data() + s * stride_;
  const double* slope = second_.data() + s * stride_;
  // On each interval the Hermite cubic is a convex blend of the two knot values plus the slope
  // terms, whose basis functions t(1 − t)² and t²(1 − t) stay below 4/27.
  double top = 0.0;
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    const double h = (i + 1 < k ? theta[i + 1] : theta[0] + kTwoPi) - theta[i];
    top = std::max(top, std::max(std::abs(rho[i]), std::abs(rho[j])) +
                            4.0 / 27.0 * std::abs(h) * (std::abs(slope[i]) + std::abs(slope[j])));
  }
  // Unwhitening stretches by at most the larger scale; the frame axes may not be exactly unit.
  const double stretch = std::max(std::abs(whitening_(s, 2)), std::abs(whitening_(s, 3))) /
                         std::hypot(whitening_(s, 0), whitening_(s, 1));
  const double axes = std::sqrt(frames_.row(s).segment<3>(3).squaredNorm() +
                                frames_.row(s).segment<3>(6).squaredNorm());
  return std::max(top * stretch, minr) * axes * (1.0 + 1e-9);
}

Positions GeneralizedCylinder::mesh(int boundary_samples, Eigen::Index first, Eigen::Index last) const {
  if (first < 0 || last > sections() || first > last) {
    throw std::invalid_argument("mesh: sections [" + std::to_string(first) + ", " +
                                std::to_string(last) + ") not within [0, " +
                                std::to_string(sections()) + ")");
  }
  detail::check_range("mesh", "boundary_samples", boundary_samples, 3,
                      CylinderOptions::kMaxBoundarySamples);
  const Eigen::Index rows = (last - first) * boundary_samples;  // <= 4096 x sections: no overflow
  if (rows > CylinderOptions::kMaxMeshPoints) {
    throw std::invalid_argument("mesh: sections x boundary_samples must be at most " +
                                std::to_string(CylinderOptions::kMaxMeshPoints) + ", got " +
                                std::to_string(last - first) + " x " +
                                std::to_string(boundary_samples) + " = " + std::to_string(rows));
  }
  Positions out(rows, 3);
  // The directions once (the same values boundary_point computes from the angle).
  std::vector<double> dx(static_cast<std::size_t>(boundary_samples)), dy(dx.size());
  for (int j = 0; j < boundary_samples; ++j) {
    const double angle = kTwoPi * j / boundary_samples;
    dx[static_cast<std::size_t>(j)] = std::cos(angle);
    dy[static_cast<std::size_t>(j)] = std::sin(angle);
  }
  for (Eigen::Index s = first; s < last; ++s) {
    for (int j = 0; j < boundary_samples; ++j) {
      out.row((s - first) * boundary_samples + j) =
          point_towards(s, dx[static_cast<std::size_t>(j)], dy[static_cast<std::size_t>(j)]).transpose();
    }
  }
  return out;
}

Reproduction reproduce(const GeneralizedCylinder& gc, const Eigen::Vector3d& p0, Eigen::Index start,
                       const std::optional<Eigen::Vector3d>& first_waypoint) {
  const Eigen::Index n = gc.sections();
  if (start < 0 || start >= n) {
    throw std::invalid_argument("start section " + std::to_string(start) + " out of range [0, " +
                                std::to_string(n) + ")");
  }
  check_point(p0, "p0");
  if (first_waypoint) check_point(*first_waypoint, "first_waypoint");
  if (first_waypoint && start + 1 >= n) {
    throw std::invalid_argument("first_waypoint needs a section after start");
  }
  Reproduction out;
  out.start_section = start;
  out.positions.resize(n - start, 3);
  const Positions& G = gc.axis();
  Eigen::Index cur = start;
  Eigen::Vector2d xy;
  if (first_waypoint) {
    out.positions.row(0) = p0.transpose();  // the vertex itself
    cur = start + 1;
    xy = gc.local(cur, *first_waypoint);
  } else {
    xy = gc.local(cur, p0);
  }
  // Eq. 4: η from the ray Γ→p through the boundary point g.
  const double r0 = xy.norm();
  double angle = 0.0, eta = 0.0;
  if (r0 > 1e-15) {
    angle = std::atan2(xy.y(), xy.x());
    eta = r0 / gc.boundary_radius(cur, angle);
  }
  out.similarity_ratio = eta;
  const double c = std::cos(angle), s = std::sin(angle);
  // Eq. 3: the local offset carried to the next rotation-minimizing frame keeps its (ν, ξ)
  // direction; Eq. 5 rescales it to η |g Γ| there.
  for (Eigen::Index t = cur; t < n; ++t) {
    const Eigen::Matrix3d F = gc.frame(t);
    const double r = eta > 0.0 ? eta * gc.boundary_radius(t, angle) : 0.0;
    out.positions.row(t - start) =
        (G.row(t).transpose() + r * (c * F.col(1) + s * F.col(2))).transpose();
  }
  return out;
}

}  // namespace gco
