#include <gco/types.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

gco::Demonstration line(int n) {
  gco::Demonstration d;
  d.time = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  d.positions = gco::Positions::Zero(n, 3);
  d.positions.col(0) = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  d.orientations = gco::Quaternions::Zero(n, 4);
  d.orientations.col(3).setOnes();
  return d;
}

}  // namespace

TEST(Demonstration, ValidAcceptsAWellFormedRecording) { EXPECT_NO_THROW(line(5).validate()); }

TEST(Demonstration, RejectsTooFewSamples) { EXPECT_THROW(line(1).validate(), std::invalid_argument); }

TEST(Demonstration, RejectsNonFiniteValues) {
  auto d = line(5);
  d.positions(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

TEST(Demonstration, RejectsNonUnitQuaternion) {
  auto d = line(5);
  d.orientations(3, 3) = 0.5;
  EXPECT_THROW(d.validate(), std::invalid_argument);
}

TEST(Demonstration, RejectsTimeThatDoesNotIncrease) {
  auto d = line(5);
  d.time(3) = d.time(2);
  try {
    d.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 3"), std::string::npos) << e.what();
  }
}

TEST(Demonstration, QuaternionRowsRoundTrip) {
  gco::Quaternions q(1, 4);
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  gco::set_quaternion(q, 0, a);
  EXPECT_TRUE(gco::quaternion_at(q, 0).isApprox(a));
}
