// The placement metric against independent truth: analytic overlaps and a Monte Carlo estimate
// written here (uniform samples in box a, counted inside box b).
#include <gco/volume.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace {

using gco::OrientedBox;

OrientedBox box(Eigen::Vector3d size, Eigen::Vector3d position = Eigen::Vector3d::Zero(),
                Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  OrientedBox b;
  b.name = "b";
  b.size = size;
  b.pose.position = position;
  b.pose.orientation = q.normalized();
  return b;
}

const Eigen::Vector3d kTile(0.595, 0.595, 0.015);

bool inside(const OrientedBox& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = b.pose.orientation.conjugate() * (p - b.pose.position);
  return (local.cwiseAbs().array() <= (b.size / 2).array()).all();
}

/// Monte Carlo volume of a ∩ b: uniform samples in a, the fraction inside b, times volume(a).
double monte_carlo(const OrientedBox& a, const OrientedBox& b, int samples, std::uint64_t seed,
                   double* fraction) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int hits = 0;
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d local(u(rng) * a.size.x(), u(rng) * a.size.y(), u(rng) * a.size.z());
    if (inside(b, a.pose.position + a.pose.orientation * local)) ++hits;
  }
  *fraction = static_cast<double>(hits) / samples;
  return *fraction * a.volume();
}

Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(IntersectionVolume, IdenticalBoxesGiveFullVolumeAndZeroDifference) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const OrientedBox a = box(kTile, Eigen::Vector3d(1.0, -2.0, 2.8), random_rotation(rng));
    EXPECT_NEAR(gco::intersection_volume(a, a), a.volume(), 1e-12);
    EXPECT_NEAR(gco::volumetric_difference(a, a), 0.0, 1e-12);
  }
}

TEST(IntersectionVolume, LateralShiftOfHalfACentimetreIsTheThreshold) {
  // Shifting a seated tile 5 mm along one edge leaves side × thickness × 5 mm uncovered.
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const OrientedBox desired = box(kTile, Eigen::Vector3d(0.3, 0.3, 2.8075), yaw);
  OrientedBox placed = desired;
  placed.pose.position += yaw * Eigen::Vector3d(0.005, 0.0, 0.0);
  const double expected = 0.595 * 0.015 * 0.005;
  EXPECT_NEAR(gco::volumetric_difference(desired, placed), expected, 1e-12);
  EXPECT_NEAR(gco::volumetric_threshold(kTile), expected, 1e-15);
  // The paper's own numbers: 60 × 1 × 0.5 cm = 30 cm³.
  EXPECT_NEAR(gco::volumetric_threshold(Eigen::Vector3d(0.6, 0.6, 0.01)), 30e-6, 1e-15);
}

TEST(IntersectionVolume, AxisAlignedOverlapsMatchTheProductOfIntervals) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> size(0.05, 1.0), pos(-0.6, 0.6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d sa(size(rng), size(rng), size(rng)), sb(size(rng), size(rng), size(rng));
    const Eigen::Vector3d pa(pos(rng), pos(rng), pos(rng)), pb(pos(rng), pos(rng), pos(rng));
    double expected = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double lo = std::max(pa[k] - sa[k] / 2, pb[k] - sb[k] / 2);
      const double hi = std::min(pa[k] + sa[k] / 2, pb[k] + sb[k] / 2);
      expected *= std::max(hi - lo, 0.0);
    }
    // The same configuration in a rotated world frame has the same volume.
    const Eigen::Quaterniond world = random_rotation(rng);
    const OrientedBox a = box(sa, world * pa, world), b = box(sb, world * pb, world);
    EXPECT_NEAR(gco::intersection_volume(a, b), expected, 1e-12) << "case " << i;
    EXPECT_NEAR(gco::intersection_volume(b, a), expected, 1e-12) << "case " << i;
  }
}

TEST(IntersectionVolume, RandomPosesAgreeWithMonteCarloWithinOnePercent) {
  int checked = 0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(-0.08, 0.08), size(0.1, 0.4);
    int cases = 0;
    while (cases < 4) {
      const OrientedBox a = box(Eigen::Vector3d(size(rng), size(rng), size(rng)),
                                Eigen::Vector3d::Zero(), random_rotation(rng));
      const OrientedBox b = box(Eigen::Vector3d(size(rng), size(rng), size(rng)),
                                Eigen::Vector3d(pos(rng), pos(rng), pos(rng)), random_rotation(rng));
      const double exact = gco::intersection_volume(a, b);
      double fraction = 0.0;
      const double estimate = monte_carlo(a, b, 400000, seed * 1000 + cases, &fraction);
      if (fraction < 0.15) continue;  // only non-trivial overlaps (MC error ≲ 0.4% there)
      EXPECT_NEAR(exact, estimate, 0.01 * estimate) << "seed " << seed << " case " << cases;
      ++cases;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16);
}

TEST(IntersectionVolume, TiltedTileAgainstSeatedTileAgreesWithMonteCarlo) {
  // The metric's real use: a thin tile, slightly tilted and shifted against the seated one.
  for (std::uint64_t seed : {5u, 6u, 7u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> shift(-0.01, 0.01), tilt(-0.02, 0.02);
    const OrientedBox desired = box(kTile, Eigen::Vector3d(0.0, 0.0, 2.8125));
    const Eigen::Quaterniond q = Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(5 * tilt(rng), Eigen::Vector3d::UnitZ());
    const OrientedBox placed =
        box(kTile, desired.pose.position + Eigen::Vector3d(shift(rng), shift(rng), 0.1 * shift(rng)), q);
    double fraction = 0.0;
    const double estimate = monte_carlo(desired, placed, 400000, seed, &fraction);
    ASSERT_GT(fraction, 0.15);
    EXPECT_NEAR(gco::intersection_volume(desired, placed), estimate, 0.01 * estimate);
  }
}

TEST(IntersectionVolume, DisjointBoxesGiveFullDifference) {
  const OrientedBox a = box(kTile, Eigen::Vector3d(0, 0, 2.8));
  OrientedBox b = a;
  b.pose.position.x() += 0.6;  // the neighbouring cell
  EXPECT_EQ(gco::intersection_volume(a, b), 0.0);
  EXPECT_NEAR(gco::volumetric_difference(a, b), a.volume(), 1e-15);
  // Touching face to face has no volume either.
  b.pose.position.x() = 0.595;
  EXPECT_NEAR(gco::intersection_volume(a, b), 0.0, 1e-12);
  // Disjoint although the bounding spheres overlap: rotated 45° about z, corners apart.
  const OrientedBox c = box(Eigen::Vector3d(1, 1, 1));
  const OrientedBox d = box(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1.2, 1.2, 0),
                            Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())));
  EXPECT_EQ(gco::intersection_volume(c, d), 0.0);
}

TEST(IntersectionVolume, ContainedBoxGivesTheSmallerVolume) {
  std::mt19937_64 rng(3);
  const OrientedBox big = box(Eigen::Vector3d(1.0, 0.8, 0.6), Eigen::Vector3d(0.1, 0.2, 0.3),
                              random_rotation(rng));
  for (int i = 0; i < 10; ++i) {
    // A small box of any orientation near the centre fits inside (its half-diagonal < 0.3 − 0.05).
    const OrientedBox small = box(Eigen::Vector3d(0.2, 0.15, 0.1),
                                  big.pose.position + 0.05 * Eigen::Vector3d::Random(), random_rotation(rng));
    EXPECT_NEAR(gco::intersection_volume(big, small), small.volume(), 1e-12);
    EXPECT_NEAR(gco::intersection_volume(small, big), small.volume(), 1e-12);
    EXPECT_NEAR(gco::volumetric_difference(big, small), big.volume() - small.volume(), 1e-12);
    EXPECT_NEAR(gco::volumetric_difference(small, big), 0.0, 1e-12);
  }
}

TEST(IntersectionVolume, RejectsBadBoxes) {
  OrientedBox good = box(kTile);
  OrientedBox zero = box(Eigen::Vector3d(0.595, 0.0, 0.015));
  zero.name = "placed";
  try {
    gco::intersection_volume(good, zero);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("placed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("size"), std::string::npos) << e.what();
  }
  OrientedBox nan = good;
  nan.pose.position.x() = std::nan("");
  EXPECT_THROW(gco::volumetric_difference(good, nan), std::invalid_argument);
  OrientedBox unnormal = good;
  unnormal.pose.orientation.coeffs() << 0, 0, 0, 2;
  EXPECT_THROW(gco::intersection_volume(unnormal, good), std::invalid_argument);
  EXPECT_THROW(gco::volumetric_threshold(Eigen::Vector3d(0.6, -0.6, 0.01)), std::invalid_argument);
}

}  // namespace
