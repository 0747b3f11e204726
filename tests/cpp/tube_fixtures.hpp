#pragma once
// Synthetic tubes with analytic truth, shared by the cylinder and orientation tests.
#include <gco/types.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>

namespace gco::tubes {

constexpr double kPi = 3.14159265358979323846;

struct Curve {
  std::function<Eigen::Vector3d(double)> point;    // c(u), u in [0, 1]
  std::function<Eigen::Vector3d(double)> tangent;  // dc/du (any length)
};

inline Curve straight_line() {
  return {[](double u) { return Eigen::Vector3d(0.1, -0.2, 1.5 * u); },
          [](double) { return Eigen::Vector3d(0, 0, 1.5); }};
}

// One and a half turns of a helix of radius 0.4 m and pitch 0.3 m per turn.
inline Curve helix() {
  const double w = 3.0 * kPi;
  return {[w](double u) {
            return Eigen::Vector3d(0.4 * std::cos(w * u), 0.4 * std::sin(w * u), 0.45 * u);
          },
          [w](double u) {
            return Eigen::Vector3d(-0.4 * w * std::sin(w * u), 0.4 * w * std::cos(w * u), 0.45);
          }};
}

// A plane S curve (y = 0.3 sin x in the z = 0.7 plane): inflection at u = 0.5.
inline Curve s_curve() {
  return {[](double u) {
            const double x = 2 * kPi * u;
            return Eigen::Vector3d(x, 0.3 * std::sin(x), 0.7);
          },
          [](double u) {
            const double x = 2 * kPi * u;
            return Eigen::Vector3d(2 * kPi, 0.3 * std::cos(x) * 2 * kPi, 0);
          }};
}

// Any orthonormal pair perpendicular to the curve's analytic tangent (the test's own frame).
inline void analytic_frame(const Curve& c, double u, Eigen::Vector3d& a, Eigen::Vector3d& b) {
  const Eigen::Vector3d t = c.tangent(u).normalized();
  Eigen::Vector3d h = std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  a = (h - h.dot(t) * t).normalized();
  b = t.cross(a);
}

// m demos on a circle of radius radius(u) around the curve, equally spaced in angle.
inline AlignedSet tube(const Curve& c, int m, int n, const std::function<double(double)>& radius,
                       double phase = 0.3) {
  AlignedSet set;
  for (int i = 0; i < m; ++i) {
    Positions p(n, 3);
    Quaternions q(n, 4);
    for (int s = 0; s < n; ++s) {
      const double u = static_cast<double>(s) / (n - 1);
      Eigen::Vector3d a, b;
      analytic_frame(c, u, a, b);
      const double th = phase + 2 * kPi * i / m;
      p.row(s) = (c.point(u) + radius(u) * (std::cos(th) * a + std::sin(th) * b)).transpose();
      // Orientations: a rotation about z by 0.5u plus a per-demo spread ±(i − (m−1)/2)·0.05,
      // symmetric, so the average is the rotation by 0.5u exactly.
      const double angle = 0.5 * u + 0.05 * (i - 0.5 * (m - 1));
      set_quaternion(q, s, Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())));
    }
    set.positions.push_back(p);
    set.orientations.push_back(q);
  }
  return set;
}

}  // namespace gco::tubes
