// The opening-passage geometry against closed forms: with the chord along the opening's long
// axis (twist 0) the slice must fit the short side only, so the minimum tilt solves
// t / sin θ + d / tan θ = opening_n, which has closed forms when t or d is 0.
#include <gco/passage.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Passage, SliceWidthClosedForm) {
  EXPECT_NEAR(gco::slice_width(0.02, kPi / 2, 0.04), 0.02, 1e-15);  // upright: the thickness
  EXPECT_NEAR(gco::slice_width(0.02, kPi / 4, 0.04), 0.02 * std::sqrt(2.0) + 0.04, 1e-15);
  EXPECT_THROW(gco::slice_width(0.02, 0.0, 0.04), std::invalid_argument);
  EXPECT_THROW(gco::slice_width(0.02, 2.0, 0.04), std::invalid_argument);
  EXPECT_THROW(gco::slice_width(-0.02, 0.5, 0.04), std::invalid_argument);
}

TEST(Passage, SliceFitsTheRotatedRectangleCondition) {
  const Eigen::Vector2d opening(0.576, 0.576);
  EXPECT_FALSE(gco::slice_fits(0.595, 0.02, 0.0, opening));  // untwisted: longer than the opening
  EXPECT_TRUE(gco::slice_fits(0.595, 0.02, kPi / 4, opening));
  // the limit twist of a square slice: 0.595 cos ψ + 0.02 sin ψ = 0.576 (binding), by bisection
  double lo = 0.0, hi = kPi / 4;
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (lo + hi);
    (0.595 * std::cos(m) + 0.02 * std::sin(m) <= 0.576 ? hi : lo) = m;
  }
  EXPECT_TRUE(gco::slice_fits(0.595, 0.02, hi + 1e-6, opening));
  EXPECT_FALSE(gco::slice_fits(0.595, 0.02, hi - 1e-6, opening));
}

TEST(Passage, MinimumTiltClosedForms) {
  const Eigen::Vector2d opening(1.1954, 0.5858);  // the chord along the long side
  // no tee depth: t / sin θ = o  =>  θ = asin(t / o)
  gco::Passage a = gco::opening_passage({0.6, 1.2, 0.05}, opening, 1e-12, 0.0);
  EXPECT_NEAR(a.minimum_tilt, std::asin(0.05 / 0.5858), 1e-7);
  // a vanishing thickness: d / tan θ = o  =>  θ = atan(d / o)
  gco::Passage b = gco::opening_passage({0.6, 1.2, 1e-12}, opening, 0.038, 0.0);
  EXPECT_NEAR(b.minimum_tilt, std::atan(0.038 / 0.5858), 1e-7);
  EXPECT_NEAR(b.height, 0.038 + 1.2 * std::sin(b.minimum_tilt), 1e-9);
}

TEST(Passage, TheMinimumTiltIsWhereTheSliceStartsToFit) {
  // a 2 x 4 ft tile, chord the short side, twisted 40 degrees in a 24 x 48 in module's opening
  const Eigen::Vector3d tile(0.60325, 1.21285, 0.015875);
  const Eigen::Vector2d opening(0.5858, 1.1954);
  const double twist = 40.0 * kPi / 180.0;
  const gco::Passage p = gco::opening_passage(tile, opening, 0.038, twist);
  auto fits = [&](double th) {
    return gco::slice_fits(tile.x(), gco::slice_width(tile.z(), th, 0.038), twist, opening);
  };
  EXPECT_TRUE(fits(p.minimum_tilt));
  EXPECT_FALSE(fits(p.minimum_tilt - 1e-6));
  EXPECT_GT(p.minimum_tilt, 0.0);
  EXPECT_NEAR(p.height, gco::passage_height(tile.y(), tile.z(), 0.038, p.minimum_tilt), 1e-15);
  // untwisted, the short side (603 mm) never fits the 586 mm opening
  EXPECT_THROW(gco::opening_passage(tile, opening, 0.038, 0.0), std::runtime_error);
}

TEST(Passage, HeightClosedForm) {
  EXPECT_NEAR(gco::passage_height(1.2, 0.016, 0.038, kPi / 2), 0.038 + 1.2, 1e-15);
  EXPECT_NEAR(gco::passage_height(1.2, 0.016, 0.038, 0.0), 0.038 + 0.016, 1e-15);
  EXPECT_THROW(gco::passage_height(1.2, 0.016, 0.038, -0.1), std::invalid_argument);
}

TEST(Passage, MinimumRoll) {
  EXPECT_NEAR(gco::minimum_roll(0.6, 1e-12, 0.3), kPi / 3, 1e-9);  // thin: acos(0.3 / 0.6)
  EXPECT_EQ(gco::minimum_roll(0.5, 0.02, 0.6), 0.0);                // fits unrolled
  const double phi = gco::minimum_roll(0.60325, 0.015875, 0.5858);
  EXPECT_NEAR(0.60325 * std::cos(phi) + 0.015875 * std::sin(phi), 0.5858, 1e-12);
  EXPECT_LT(0.60325 * std::cos(phi - 1e-6) + 0.015875 * std::sin(phi - 1e-6) - 0.5858, 1e-6);
  EXPECT_GT(0.60325 * std::cos(phi - 1e-6) + 0.015875 * std::sin(phi - 1e-6), 0.5858);
  EXPECT_THROW(gco::minimum_roll(0.6, 0.4, 0.3), std::runtime_error);
}

TEST(Passage, HalfDiagonal) {
  EXPECT_NEAR(gco::component_half_diagonal({0.3, 0.4, 1.2}), 0.65, 1e-15);  // 3-4-12-13
  EXPECT_THROW(gco::component_half_diagonal({0.3, 0.0, 1.2}), std::invalid_argument);
}

}  // namespace
