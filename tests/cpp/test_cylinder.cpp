#include <gco/generalized_cylinder.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "expect_invalid.hpp"
#include "tube_fixtures.hpp"

using namespace gco;
using gco::tubes::Curve;
using gco::tubes::kPi;

namespace {

constexpr double kR = 0.05;

class CircleTube : public ::testing::TestWithParam<int> {
 protected:
  Curve curve() const { return GetParam() == 0 ? tubes::straight_line() : tubes::helix(); }
};

TEST_P(CircleTube, AreaBoundaryAndFramesMatchTheCircle) {
  const Curve c = curve();
  for (double phase : {0.0, 0.3, 1.1}) {
    const auto gc = GeneralizedCylinder::encode(
        tubes::tube(c, 4, 400, [](double) { return kR; }, phase));
    ASSERT_EQ(gc.sections(), 400);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    for (Eigen::Index s = 0; s < gc.sections(); ++s) {
      EXPECT_NEAR(gc.area(s), kPi * kR * kR, 0.02 * kPi * kR * kR) << "section " << s;
      for (int j = 0; j < 5; ++j) {
        const double a = angle(rng);
        EXPECT_NEAR(gc.boundary_radius(s, a), kR, 0.01 * kR) << "section " << s;
        // g_s lies at distance r from the analytic axis point.
        const double u = static_cast<double>(s) / (gc.sections() - 1);
        EXPECT_NEAR((gc.boundary_point(s, a) - c.point(u)).norm(), kR, 0.01 * kR);
      }
      const Eigen::Matrix3d F = gc.frame(s);
      EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-9);
      EXPECT_NEAR(F.determinant(), 1.0, 1e-9);
      const double u = static_cast<double>(s) / (gc.sections() - 1);
      EXPECT_GT(F.col(0).dot(c.tangent(u).normalized()), 0.9999);
    }
  }
}

TEST_P(CircleTube, ReproductionFromHalfRatioStaysAtHalfRadius) {
  const Curve c = curve();
  const auto gc = GeneralizedCylinder::encode(tubes::tube(c, 4, 300, [](double) { return kR; }));
  for (double a : {0.2, 2.0, -2.5}) {
    const Eigen::Matrix3d F = gc.frame(0);
    // 3 mm off the plane: reproduce projects p0 onto section 0 first.
    const Eigen::Vector3d p0 = gc.axis().row(0).transpose() +
                               0.5 * kR * (std::cos(a) * F.col(1) + std::sin(a) * F.col(2)) +
                               0.003 * F.col(0);
    const Reproduction rep = reproduce(gc, p0);
    ASSERT_EQ(rep.positions.rows(), gc.sections());
    EXPECT_NEAR(rep.similarity_ratio, 0.5, 0.005);
    for (Eigen::Index t = 0; t < rep.positions.rows(); ++t) {
      const double u = static_cast<double>(t) / (gc.sections() - 1);
      const Eigen::Vector3d p = rep.positions.row(t).transpose();
      EXPECT_NEAR((p - c.point(u)).norm(), 0.5 * kR, 0.01 * kR) << "waypoint " << t;
      EXPECT_NEAR(gc.frame(t).col(0).dot(p - gc.axis().row(t).transpose()), 0.0, 1e-12);
      EXPECT_TRUE(gc.contains(p));
    }
  }
  // From a later section.
  const Eigen::Vector3d p1 = gc.boundary_point(100, 1.0) * 0.25 + gc.axis().row(100).transpose() * 0.75;
  const Reproduction later = reproduce(gc, p1, 100);
  EXPECT_EQ(later.start_section, 100);
  EXPECT_EQ(later.positions.rows(), gc.sections() - 100);
  EXPECT_NEAR(later.similarity_ratio, 0.25, 0.005);
}

TEST_P(CircleTube, ContainsInsideNotOutside) {
  const Curve c = curve();
  const int n = 300;
  const auto gc = GeneralizedCylinder::encode(tubes::tube(c, 4, n, [](double) { return kR; }));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    const double u = 0.02 + 0.96 * unit(rng);
    Eigen::Vector3d a, b;
    tubes::analytic_frame(c, u, a, b);
    const double th = 2 * kPi * unit(rng);
    const Eigen::Vector3d dir = std::cos(th) * a + std::sin(th) * b;
    const Eigen::Vector3d inside = c.point(u) + 0.9 * kR * unit(rng) * dir;
    const Eigen::Vector3d outside = c.point(u) + kR * (1.1 + unit(rng)) * dir;
    EXPECT_TRUE(gc.contains(inside)) << "u " << u;
    EXPECT_FALSE(gc.contains(outside)) << "u " << u;
    const auto s = gc.section_of(inside);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(static_cast<double>(*s), u * (n - 1), 1.5);
  }
  // Beyond both ends along the axis.
  EXPECT_FALSE(gc.contains(c.point(0.0) - 0.05 * c.tangent(0.0).normalized()));
  EXPECT_FALSE(gc.contains(c.point(1.0) + 0.05 * c.tangent(1.0).normalized()));
}

TEST_P(CircleTube, SamplesAreUniformInsideTheSection) {
  const auto gc = GeneralizedCylinder::encode(
      tubes::tube(curve(), 4, 100, [](double) { return kR; }));
  int within_half_area = 0;
  const int N = 4000;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d p = gc.sample(40, static_cast<std::uint64_t>(i));
    const Eigen::Vector2d xy = gc.local(40, p);
    EXPECT_NEAR(gc.frame(40).col(0).dot(p - gc.axis().row(40).transpose()), 0.0, 1e-12);
    EXPECT_LE(xy.norm(), kR * 1.0001);
    // Uniform in a disc: P(|x| < r/√2) = 1/2.
    if (xy.norm() < kR / std::sqrt(2.0)) ++within_half_area;
  }
  EXPECT_NEAR(static_cast<double>(within_half_area) / N, 0.5, 0.03);
  EXPECT_TRUE(gc.sample(40, 5).isApprox(gc.sample(40, 5)));  // reproducible from the seed
}

INSTANTIATE_TEST_SUITE_P(Axes, CircleTube, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "Straight" : "Helix"; });

TEST(GeneralizedCylinder, EllipseIsExactAndAffineBoundary) {
  // Four points at the ends of an ellipse's axes: whitened they are a square, so the section
  // is that ellipse, area π a b.
  const double A = 0.08, B = 0.02;
  AlignedSet set;
  const int n = 50;
  const Eigen::Vector2d pts[4] = {{A, 0}, {0, B}, {-A, 0}, {0, -B}};
  for (const auto& q : pts) {
    Positions p(n, 3);
    for (int s = 0; s < n; ++s) p.row(s) << q.x(), q.y(), 0.01 * s;
    set.positions.push_back(p);
  }
  const auto gc = GeneralizedCylinder::encode(set);
  for (Eigen::Index s = 0; s < n; ++s) {
    EXPECT_NEAR(gc.area(s), kPi * A * B, 1e-3 * kPi * A * B);
    // Boundary passes through the data points.
    for (const auto& q : pts) {
      const Eigen::Vector2d xy = gc.local(s, Eigen::Vector3d(q.x(), q.y(), 0.01 * s));
      EXPECT_NEAR(gc.boundary_radius(s, std::atan2(xy.y(), xy.x())), xy.norm(), 1e-9);
    }
  }
}

TEST(GeneralizedCylinder, FramesRotationMinimizingThroughAnInflection) {
  const Curve c = tubes::s_curve();
  const auto gc = GeneralizedCylinder::encode(tubes::tube(c, 3, 600, [](double) { return kR; }));
  // For a plane curve, a rotation-minimizing frame keeps a constant angle to the plane normal
  // (a Frenet normal would lie in the plane and flip sign at the inflection, u = 0.5).
  const double nz0 = gc.frame(0).col(1).z();
  for (Eigen::Index s = 0; s < gc.sections(); ++s) {
    const Eigen::Matrix3d F = gc.frame(s);
    EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_NEAR(F.col(1).z(), nz0, 1e-6) << "section " << s;
    if (s > 0) {
      const Eigen::Matrix3d P = gc.frame(s - 1);
      EXPECT_GT(F.col(1).dot(P.col(1)), 0.99) << "flip at section " << s;
      EXPECT_GT(F.col(2).dot(P.col(2)), 0.99) << "flip at section " << s;
    }
    EXPECT_NEAR(gc.area(s), kPi * kR * kR, 0.02 * kPi * kR * kR);
  }
}

TEST(GeneralizedCylinder, DegenerateSectionsGetTheMinimumRadius) {
  const int n = 20;
  CylinderOptions opt;
  opt.minimum_radius = 2e-3;
  // Coincident: all demos identical.
  AlignedSet same;
  Positions p(n, 3);
  for (int s = 0; s < n; ++s) p.row(s) << 0.0, 0.1 * s, 0.0;
  for (int i = 0; i < 4; ++i) same.positions.push_back(p);
  // Collinear: three demos on a line through the axis, in the section plane.
  AlignedSet line;
  for (double off : {-0.05, 0.0, 0.05}) {
    Positions q = p;
    q.col(0).array() += off;
    line.positions.push_back(q);
  }
  // A single point demo (n samples at the same place): the axis has no tangent at all.
  AlignedSet still;
  for (double off : {-0.05, 0.0, 0.05}) {
    Positions q = Positions::Zero(n, 3);
    q.col(0).array() += off;
    still.positions.push_back(q);
  }
  for (const AlignedSet* set : {&same, &line, &still}) {
    const auto gc = GeneralizedCylinder::encode(*set, opt);
    for (Eigen::Index s = 0; s < n; ++s) {
      EXPECT_TRUE(gc.degenerate(s));
      EXPECT_DOUBLE_EQ(gc.boundary_radius(s, 0.7), 2e-3);
      EXPECT_NEAR(gc.area(s), kPi * 4e-6, 1e-15);
      EXPECT_TRUE(gc.frame(s).allFinite());
      EXPECT_TRUE(gc.sample(s, 3).allFinite());
    }
    const Reproduction rep = reproduce(gc, gc.axis().row(0).transpose() + Eigen::Vector3d(0, 0, 1e-3));
    EXPECT_TRUE(rep.positions.allFinite());
    EXPECT_TRUE(std::isfinite(rep.similarity_ratio));
    EXPECT_TRUE(gc.mesh(8).allFinite());
  }
}

TEST(GeneralizedCylinder, DegenerateAndOddInputsNeverNaN) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    AlignedSet set;
    const int m = 3 + trial % 4, n = 5 + trial % 7;
    for (int i = 0; i < m; ++i) {
      Positions p(n, 3);
      for (int s = 0; s < n; ++s) {
        // Mix of clustered, duplicated and scattered points.
        p.row(s) << g(rng) * (trial % 3 ? 1e-4 : 0.1), (i % 2) * g(rng), (trial % 5 ? s : 0);
      }
      set.positions.push_back(p);
    }
    const auto gc = GeneralizedCylinder::encode(set);
    EXPECT_TRUE(gc.areas().allFinite());
    EXPECT_TRUE((gc.areas().array() > 0).all());
    for (Eigen::Index s = 0; s < n; ++s) {
      for (double a = -3; a < 3; a += 0.37) {
        const double r = gc.boundary_radius(s, a);
        EXPECT_TRUE(std::isfinite(r));
        EXPECT_GE(r, gc.options().minimum_radius);
      }
    }
    const Reproduction rep = reproduce(gc, set.positions[0].row(0).transpose());
    EXPECT_TRUE(rep.positions.allFinite());
  }
}

TEST(GeneralizedCylinder, BadInputThrows) {
  AlignedSet two;
  two.positions.assign(2, Positions::Zero(5, 3));
  EXPECT_THROW(GeneralizedCylinder::encode(two), std::invalid_argument);
  AlignedSet ragged;
  ragged.positions = {Positions::Zero(5, 3), Positions::Zero(5, 3), Positions::Zero(4, 3)};
  EXPECT_THROW(GeneralizedCylinder::encode(ragged), std::invalid_argument);
  AlignedSet nan;
  nan.positions.assign(3, Positions::Zero(5, 3));
  nan.positions[1](2, 1) = std::nan("");
  EXPECT_THROW(GeneralizedCylinder::encode(nan), std::invalid_argument);
  AlignedSet ok;
  ok.positions.assign(3, Positions::Zero(5, 3));
  ok.orientations.assign(2, Quaternions::Zero(5, 4));
  EXPECT_THROW(GeneralizedCylinder::encode(ok), std::invalid_argument);
  ok.orientations.clear();
  CylinderOptions bad;
  bad.minimum_radius = 0;
  EXPECT_THROW(GeneralizedCylinder::encode(ok, bad), std::invalid_argument);
  const auto gc = GeneralizedCylinder::encode(ok);
  EXPECT_THROW(gc.area(5), std::invalid_argument);
  EXPECT_THROW(gc.frame(-1), std::invalid_argument);
  EXPECT_THROW(reproduce(gc, Eigen::Vector3d::Zero(), 5), std::invalid_argument);
  EXPECT_THROW(reproduce(gc, Eigen::Vector3d(std::nan(""), 0, 0)), std::invalid_argument);
  EXPECT_THROW(gc.mesh(2), std::invalid_argument);
}

TEST(GeneralizedCylinder, VertexCaseUsesTheFirstWaypoint) {
  // Demos fan out from a common vertex: section 0 collapses, η comes from section 1.
  const int n = 100;
  AlignedSet set;
  for (int i = 0; i < 4; ++i) {
    Positions p(n, 3);
    const double th = kPi / 2 * i;
    for (int s = 0; s < n; ++s) {
      const double r = kR * std::min(1.0, s / 10.0);
      p.row(s) << r * std::cos(th), r * std::sin(th), 0.01 * s;
    }
    set.positions.push_back(p);
  }
  const auto gc = GeneralizedCylinder::encode(set);
  const Eigen::Vector3d vertex(0, 0, 0);
  const Eigen::Vector3d w1 = gc.axis().row(1).transpose() +
                             0.5 * (gc.boundary_point(1, 0.4) - gc.axis().row(1).transpose());
  const Reproduction rep = reproduce(gc, vertex, 0, w1);
  EXPECT_TRUE(rep.positions.row(0).isZero());
  EXPECT_NEAR(rep.similarity_ratio, 0.5, 1e-9);
  EXPECT_TRUE(rep.positions.row(1).transpose().isApprox(w1, 1e-12));
  for (Eigen::Index t = 10; t < n; ++t) {
    EXPECT_NEAR((rep.positions.row(t) - gc.axis().row(t)).norm(), 0.5 * kR, 0.01 * kR);
  }
}

// From real aligned data (four tile demos after DTW): two points lie at nearly one angle about Γ
// but at different radii; a C² polar spline swings out to ~2 m there.
TEST(GeneralizedCylinder, NearlyCoincidentAnglesDoNotOvershoot) {
  std::vector<Eigen::Vector2d> pts = {{0.0062, 0.0284}, {0.0014, -0.005}, {0.0042, -0.0152},
                                      {-0.0118, -0.0082}};
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : pts) mean += q / 4.0;
  AlignedSet set;
  const int n = 5;
  for (const auto& q : pts) {
    Positions p(n, 3);
    for (int s = 0; s < n; ++s) p.row(s) << q.x() - mean.x(), q.y() - mean.y(), 0.001 * s;
    set.positions.push_back(p);
  }
  const auto gc = GeneralizedCylinder::encode(set);
  double rmax = 0.0;
  for (auto& q : pts) rmax = std::max(rmax, (q - mean).norm());
  // Star polygon through the points ordered by angle about Γ: the curve must enclose it.
  std::vector<Eigen::Vector2d> local;
  for (auto& q : pts) local.push_back(gc.local(2, Eigen::Vector3d(q.x() - mean.x(), q.y() - mean.y(), 0.002)));
  std::sort(local.begin(), local.end(), [](const auto& a, const auto& b) {
    return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());
  });
  double polygon = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const auto& a = local[i];
    const auto& b = local[(i + 1) % local.size()];
    polygon += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  EXPECT_GE(gc.area(2), polygon);
  EXPECT_LE(gc.area(2), kPi * rmax * rmax);
  for (double a = -kPi; a < kPi; a += 0.01) EXPECT_LE(gc.boundary_radius(2, a), 1.5 * rmax);
  for (const auto& q : local) {
    EXPECT_NEAR(gc.boundary_radius(2, std::atan2(q.y(), q.x())), q.norm(), 1e-9);
  }
}

// Positions noisy at the scale of the axis step tilt neighbouring section planes so that they
// cross inside the tube; a reproduced waypoint must still be inside.
TEST(GeneralizedCylinder, ContainsReproductionOnANoisyAxis) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 2e-4);
    AlignedSet set = tubes::tube(tubes::straight_line(), 4, 1500, [](double) { return 0.01; });
    for (auto& p : set.positions) {
      for (Eigen::Index s = 0; s < p.rows(); ++s) p.row(s) += Eigen::RowVector3d(noise(rng), noise(rng), noise(rng));
    }
    const auto gc = GeneralizedCylinder::encode(set);
    for (double eta : {0.3, 0.95}) {
      const Eigen::Vector3d p0 = gc.axis().row(0).transpose() +
                                 eta * (gc.boundary_point(0, 1.0) - gc.axis().row(0).transpose());
      const Reproduction rep = reproduce(gc, p0);
      for (Eigen::Index t = 0; t < rep.positions.rows(); ++t) {
        ASSERT_TRUE(gc.contains(rep.positions.row(t).transpose())) << "seed " << seed << " t " << t;
      }
    }
    // Well outside: three times the radius from the true axis.
    for (double u = 0.05; u < 1.0; u += 0.1) {
      EXPECT_FALSE(gc.contains(tubes::straight_line().point(u) + Eigen::Vector3d(0.03, 0, 0)));
    }
  }
}

// The tile tilts in place: for 300 samples the demos hover with 0.2 mm noise. Section planes
// must not spin there, so the reproduction moves no more per step than the demos do.
TEST(GeneralizedCylinder, HoverKeepsFramesAndReproductionSteady) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 2e-4);
    const int n = 1500;
    AlignedSet set;
    for (int i = 0; i < 4; ++i) {
      const double th = 0.3 + kPi / 2 * i;
      Positions p(n, 3);
      for (int s = 0; s < n; ++s) {
        const double u = s < 600 ? 0.5 * s / 599.0 : s < 900 ? 0.5 : 0.5 + 0.5 * (s - 900) / 599.0;
        p.row(s) << 0.3 * std::sin(2 * u) + 0.01 * std::cos(th) + noise(rng),
            0.01 * std::sin(th) + noise(rng), u + noise(rng);
      }
      set.positions.push_back(p);
    }
    double demo_step = 0.0;
    for (const auto& p : set.positions) {
      for (int s = 1; s < n; ++s) demo_step = std::max(demo_step, (p.row(s) - p.row(s - 1)).norm());
    }
    const auto gc = GeneralizedCylinder::encode(set);
    for (Eigen::Index s = 1; s < n; ++s) {
      EXPECT_GT(gc.frame(s).col(1).dot(gc.frame(s - 1).col(1)), 0.99) << "seed " << seed << " s " << s;
    }
    const Eigen::Vector3d p0 = gc.axis().row(0).transpose() +
                               0.8 * (gc.boundary_point(0, 0.5) - gc.axis().row(0).transpose());
    const Reproduction rep = reproduce(gc, p0);
    for (Eigen::Index t = 1; t < n; ++t) {
      EXPECT_LE((rep.positions.row(t) - rep.positions.row(t - 1)).norm(), demo_step) << "t " << t;
    }
  }
}

// ---------------------------------------------------------------- bounded sizes (issue 26)

TEST(GeneralizedCylinder, AMeshBeyondItsPointBoundIsAnInvalidArgument) {
  // 2500 sections: mesh(4096) would be 10^7 + 240,000 rows (it was allocated, 246 MB).
  const auto gc = GeneralizedCylinder::encode(
      tubes::tube(tubes::straight_line(), 3, 2500, [](double) { return kR; }));
  gco::test::expect_invalid([&] { gc.mesh(4096); },
                            {"mesh: sections x boundary_samples", "at most 10000000",
                             "got 2500 x 4096 = 10240000"});
  gco::test::expect_invalid([&] { gc.mesh(4097, 0, 1); },
                            {"mesh: boundary_samples", "[3, 4096]", "got 4097"});
  gco::test::expect_invalid([&] { gc.mesh(2); }, {"mesh: boundary_samples", "got 2"});
  // Exactly at the bound: every row is the boundary point.
  const Positions mesh = gc.mesh(4000);
  ASSERT_EQ(mesh.rows(), CylinderOptions::kMaxMeshPoints);
  for (const Eigen::Index i : {Eigen::Index{0}, Eigen::Index{4321}, mesh.rows() / 2, mesh.rows() - 1}) {
    EXPECT_NEAR((mesh.row(i) - gc.axis().row(i / 4000)).norm(),
                gc.boundary_radius(i / 4000, 2 * kPi * static_cast<double>(i % 4000) / 4000), 1e-12);
  }
}

TEST(GeneralizedCylinder, MoreDemonstrationsThanTheBoundAreAnInvalidArgument) {
  // Each section solves an m × m spline system (m² memory, m³ time).
  const auto circle = [](double) { return kR; };
  gco::test::expect_invalid(
      [&] {
        GeneralizedCylinder::encode(tubes::tube(tubes::straight_line(),
                                                static_cast<int>(kMaxDemonstrations) + 1, 4, circle));
      },
      {"GeneralizedCylinder.encode: demonstrations", "[3, 200]", "got 201"});
  // At the bound: 200 points on a circle give the circle.
  const auto gc = GeneralizedCylinder::encode(
      tubes::tube(tubes::straight_line(), static_cast<int>(kMaxDemonstrations), 4, circle));
  EXPECT_EQ(gc.demonstrations().demonstrations(), kMaxDemonstrations);
  for (Eigen::Index s = 0; s < gc.sections(); ++s) {
    EXPECT_NEAR(gc.area(s), kPi * kR * kR, 1e-9 * kR * kR) << s;
    EXPECT_NEAR(gc.boundary_radius(s, 0.123), kR, 1e-9) << s;
  }
}

TEST(GeneralizedCylinder, MeshShape) {
  const auto gc = GeneralizedCylinder::encode(
      tubes::tube(tubes::straight_line(), 3, 30, [](double) { return kR; }));
  const Positions mesh = gc.mesh(16);
  ASSERT_EQ(mesh.rows(), 30 * 16);
  for (Eigen::Index i = 0; i < mesh.rows(); ++i) {
    EXPECT_NEAR((mesh.row(i) - gc.axis().row(i / 16)).norm(), gc.boundary_radius(i / 16, 2 * kPi * (i % 16) / 16), 1e-12);
  }
}

}  // namespace

namespace {

TEST(GeneralizedCylinder, RadiusBoundHoldsEveryBoundaryPointAndPartialMeshesAgree) {
  // Irregular sections from scattered demonstrations (m = 7, radii and phases drawn): the
  // bound is checked on 720 directions per section, and is not absurdly loose.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Curve& c : {tubes::helix(), tubes::s_curve()}) {
    AlignedSet set;
    const int n = 60;
    for (int i = 0; i < 7; ++i) {
      const double r0 = 0.02 + 0.08 * u(rng), th = 6.283 * u(rng);
      const auto one = tubes::tube(c, 1, n, [&](double x) { return r0 * (1 + 0.5 * std::sin(7 * x)); }, th);
      set.positions.push_back(one.positions[0]);
    }
    const auto gc = GeneralizedCylinder::encode(set);
    double loosest = 0.0;
    for (Eigen::Index s = 0; s < gc.sections(); ++s) {
      const double bound = gc.radius_bound(s);
      double top = 0.0;
      for (int j = 0; j < 720; ++j) {
        top = std::max(top, (gc.boundary_point(s, 2 * kPi * j / 720) - gc.axis().row(s).transpose()).norm());
      }
      EXPECT_LE(top, bound) << "section " << s;
      loosest = std::max(loosest, bound / top);
    }
    EXPECT_LT(loosest, 3.0);
    const Positions all = gc.mesh(12), part = gc.mesh(12, 17, 40);
    ASSERT_EQ(part.rows(), 23 * 12);
    EXPECT_EQ(part, all.middleRows(17 * 12, 23 * 12));  // bit for bit
    EXPECT_THROW(gc.mesh(12, 10, 5), std::invalid_argument);
    EXPECT_THROW(gc.mesh(12, 0, gc.sections() + 1), std::invalid_argument);
  }
}

}  // namespace
