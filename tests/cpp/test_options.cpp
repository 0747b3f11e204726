// Every options struct's check(): the defaults pass, each field outside its documented range
// (non-finite, negative, above the upper bound) throws std::invalid_argument naming the field.
#include <gco/gco.hpp>
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>

#include "expect_invalid.hpp"

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename Options>
void expect_rejected(const std::function<void(Options&)>& set, const std::string& field) {
  Options o;
  set(o);
  try {
    o.check();
    ADD_FAILURE() << field << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Options, DefaultsAreValid) {
  EXPECT_NO_THROW(gco::IkOptions{}.check());
  EXPECT_NO_THROW(gco::PreprocessOptions{}.check());
  EXPECT_NO_THROW(gco::CylinderOptions{}.check());
  EXPECT_NO_THROW(gco::CriticalOptions{}.check());
  EXPECT_NO_THROW(gco::PlannerOptions{}.check());
}

TEST(Options, IkRangesAreEnforced) {
  using O = gco::IkOptions;
  for (double bad : {kNan, kInf, 0.0, -1.0}) {
    expect_rejected<O>([&](O& o) { o.position_tolerance = bad; }, "position_tolerance");
    expect_rejected<O>([&](O& o) { o.orientation_tolerance = bad; }, "orientation_tolerance");
    expect_rejected<O>([&](O& o) { o.max_joint_step = bad; }, "max_joint_step");
  }
  expect_rejected<O>([](O& o) { o.orientation_weight = kInf; }, "orientation_weight");
  expect_rejected<O>([](O& o) { o.restarts = -1; }, "restarts");
  expect_rejected<O>([](O& o) { o.restarts = O::kMaxRestarts + 1; }, "restarts");
  expect_rejected<O>([](O& o) { o.max_iterations = 0; }, "max_iterations");
  expect_rejected<O>([](O& o) { o.max_iterations = O::kMaxIterations + 1; }, "max_iterations");
  O edge;
  edge.restarts = O::kMaxRestarts;
  edge.max_iterations = O::kMaxIterations;
  edge.orientation_weight = 0;  // position-only is in range
  EXPECT_NO_THROW(edge.check());
}

TEST(Options, PreprocessRangesAreEnforced) {
  using O = gco::PreprocessOptions;
  expect_rejected<O>([](O& o) { o.samples = 1; }, "samples");
  expect_rejected<O>([](O& o) { o.samples = O::kMaxSamples + 1; }, "samples");
  for (double bad : {kNan, kInf, -1e-9}) {
    expect_rejected<O>([&](O& o) { o.eps_position = bad; }, "eps_position");
    expect_rejected<O>([&](O& o) { o.eps_angle = bad; }, "eps_angle");
    expect_rejected<O>([&](O& o) { o.idle_position = bad; }, "idle_position");
    expect_rejected<O>([&](O& o) { o.idle_angle = bad; }, "idle_angle");
    expect_rejected<O>([&](O& o) { o.angle_scale = bad; }, "angle_scale");
  }
}

TEST(Options, CylinderCriticalAndPlannerRangesAreEnforced) {
  using C = gco::CylinderOptions;
  expect_rejected<C>([](C& o) { o.minimum_radius = 0; }, "minimum_radius");
  expect_rejected<C>([](C& o) { o.minimum_radius = 1e308; }, "minimum_radius");
  expect_rejected<C>([](C& o) { o.boundary_samples = C::kMaxBoundarySamples + 1; },
                     "boundary_samples");
  expect_rejected<C>([](C& o) { o.tangent_span = kNan; }, "tangent_span");
  using K = gco::CriticalOptions;
  expect_rejected<K>([](K& o) { o.k = -1; }, "k");
  expect_rejected<K>([](K& o) { o.plane_normal.setZero(); }, "plane_normal");
  expect_rejected<K>([](K& o) { o.plane_point.x() = kInf; }, "plane_point");
  expect_rejected<K>([](K& o) { o.component_half_diagonal = kInf; }, "component_half_diagonal");
  expect_rejected<K>([](K& o) { o.window = {0.5, 0.5}; }, "window");
  expect_rejected<K>([](K& o) { o.anchored_from = -2; }, "anchored_from");
  using P = gco::PlannerOptions;
  expect_rejected<P>([](P& o) { o.connection_spacing = kInf; }, "connection_spacing");
  expect_rejected<P>([](P& o) { o.coplanar_tolerance = kNan; }, "coplanar_tolerance");
  expect_rejected<P>([](P& o) { o.shift_ratio = 1.5; }, "shift_ratio");
  expect_rejected<P>([](P& o) { o.guide = -2; }, "guide");
  // Nested options are checked too.
  expect_rejected<P>([](P& o) { o.ik.position_tolerance = kNan; }, "position_tolerance");
  expect_rejected<P>([](P& o) { o.cylinder.minimum_radius = -1; }, "minimum_radius");
}

TEST(Overflow, RaisesInsteadOfInf) {
  gco::OrientedBox huge{"b", Eigen::Vector3d::Constant(1e300), {}};
  gco::OrientedBox unit{"u", Eigen::Vector3d::Ones(), {}};
  EXPECT_THROW(gco::intersection_volume(huge, unit), std::invalid_argument);
  EXPECT_THROW(gco::volumetric_threshold(Eigen::Vector3d::Constant(1e300)), std::invalid_argument);
  // The average is scale-invariant, so huge weights give the unweighted answer, not NaN.
  gco::Quaternions q(2, 4);
  q << 0, 0, 0, 1, 0, 0, std::sin(0.1), std::cos(0.1);
  const Eigen::Quaterniond a = gco::average_quaternion(q, Eigen::Vector2d::Constant(1e308));
  const Eigen::Quaterniond b = gco::average_quaternion(q);
  EXPECT_NEAR(std::abs(a.coeffs().dot(b.coeffs())), 1.0, 1e-12);
  Eigen::MatrixXd path(3, 1);
  path << 0, 1, 2;
  EXPECT_THROW(gco::time_parameterize(path, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1),
                                      1e-308),
               std::invalid_argument);
}

TEST(TimeParameterize, ASingleSegmentRespectsTheVelocityLimit) {
  // 10 rad at 1 rad/s takes at least 10 s, however high the acceleration limit (the fuzz
  // campaign found a lone segment timed by acceleration alone: 0.63 s, 16 rad/s).
  Eigen::MatrixXd path(2, 1);
  path << 0, 10;
  const Eigen::VectorXd t = gco::time_parameterize(path, Eigen::VectorXd::Ones(1),
                                                   Eigen::VectorXd::Constant(1, 100.0));
  EXPECT_GE(t(1), 10.0 * (1 - 1e-12));
}

TEST(TimeParameterize, MotionLostBelowTheTimesResolutionIsAnError) {
  // 1e300 rad first (finite times, ~1e300 s), then 0.3 rad: its fraction of a second is below
  // the ulp of the time before it, so that joint would move in no time (the fuzz campaign's
  // last silent wrong result). A path of ordinary size keeps every segment's time.
  Eigen::MatrixXd path(3, 1);
  path << 1e300, 0, 0.3;
  EXPECT_THROW(gco::time_parameterize(path, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1)),
               std::invalid_argument);
  path << 0, 1, 1.3;
  const Eigen::VectorXd t =
      gco::time_parameterize(path, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1));
  EXPECT_GT(t(2), t(1));
}

// ---------------------------------------------------------------- bounded sizes (issue 26)

TEST(Options, CountsBeyondTheirBoundsNameTheFieldTheValueAndTheRange) {
  using gco::test::expect_invalid;
  gco::CriticalOptions k;
  k.k = gco::kMaxWaypoints + 1;
  expect_invalid([&] { k.check(); }, {"CriticalOptions.k", "[0, 1000000]", "got 1000001"});
  k.k = gco::kMaxWaypoints;
  EXPECT_NO_THROW(k.check());
  gco::PlannerOptions p;
  p.seat_symmetry = gco::PlannerOptions::kMaxSeatSymmetry + 1;  // each yaw is tried: a loop
  expect_invalid([&] { p.check(); }, {"PlannerOptions.seat_symmetry", "[1, 360]", "got 361"});
  p.seat_symmetry = std::numeric_limits<int>::max();
  expect_invalid([&] { p.check(); }, {"PlannerOptions.seat_symmetry", "got 2147483647"});
  p.seat_symmetry = gco::PlannerOptions::kMaxSeatSymmetry;
  EXPECT_NO_THROW(p.check());
  p.critical.k = gco::kMaxWaypoints + 1;  // nested
  expect_invalid([&] { p.check(); }, {"CriticalOptions.k"});
  gco::PreprocessOptions o;
  o.band = gco::kMaxDtwBand + 1;
  expect_invalid([&] { o.check(); }, {"PreprocessOptions.band", "< 0 (none) or in [0, 1073741824]",
                                      "got 1073741825"});
  for (const Eigen::Index band : {gco::kMaxDtwBand, Eigen::Index{0}, Eigen::Index{-1},
                                  std::numeric_limits<Eigen::Index>::min()}) {
    o.band = band;
    EXPECT_NO_THROW(o.check()) << band;
  }
}

TEST(TimeParameterize, SizesOutsideTheirBoundsAreInvalidArguments) {
  using gco::test::expect_invalid;
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(1);
  // No joint column: the old code took the largest of no values (a crash).
  const Eigen::MatrixXd no_joints(5, 0);
  expect_invalid([&] { gco::time_parameterize(no_joints, Eigen::VectorXd(), Eigen::VectorXd()); },
                 {"time_parameterize", "no joints"});
  expect_invalid([&] { gco::timed_trajectory(no_joints, Eigen::VectorXd(), Eigen::VectorXd()); },
                 {"time_parameterize", "no joints"});
  expect_invalid([&] { gco::time_parameterize(Eigen::MatrixXd(0, 1), one, one); },
                 {"time_parameterize: waypoints", "[1, 1000000]", "got 0"});
  const Eigen::MatrixXd long_path = Eigen::VectorXd::LinSpaced(gco::kMaxWaypoints + 1, 0.0, 1.0);
  expect_invalid([&] { gco::time_parameterize(long_path, one, one); },
                 {"time_parameterize: waypoints", "[1, 1000000]", "got 1000001"});
  // Within the bound, still the velocity limit: 1 rad at 1 rad/s takes at least 1 s.
  const Eigen::MatrixXd path = Eigen::VectorXd::LinSpaced(1000, 0.0, 1.0);
  const Eigen::VectorXd t = gco::time_parameterize(path, one, Eigen::VectorXd::Constant(1, 100.0));
  ASSERT_EQ(t.size(), 1000);
  EXPECT_GE(t(999), 1.0 * (1 - 1e-12));
}

}  // namespace

// check_rates: the rule's own output passes; each departure is found where it was made.
TEST(CheckRates, TheTimingsOwnRatesPassAndEachSpoilingIsFound) {
  Eigen::MatrixXd q(6, 2);
  q << 0, 0, 0.1, 0.05, 0.3, 0.1, 0.6, 0.1, 0.8, 0.05, 0.9, 0.0;
  Eigen::Vector2d v(1.0, 0.5), a(2.0, 1.0);
  const gco::Trajectory tr = gco::timed_trajectory(q, v, a);
  EXPECT_EQ(gco::check_rates(tr.time, tr.positions, tr.velocities, tr.accelerations, v, a, 1e-6).kind,
            gco::RateCheck::Kind::Ok);
  Eigen::MatrixXd vel = tr.velocities;
  vel(3, 1) += 0.01;
  auto r = gco::check_rates(tr.time, tr.positions, vel, tr.accelerations, v, a, 1e-6);
  EXPECT_EQ(r.kind, gco::RateCheck::Kind::Velocity);
  EXPECT_EQ(r.sample, 3);
  EXPECT_EQ(r.joint, 1);
  Eigen::MatrixXd acc = tr.accelerations * 3.0;
  EXPECT_EQ(gco::check_rates(tr.time, tr.positions, tr.velocities, acc, v, a, 1e-6).kind,
            gco::RateCheck::Kind::Acceleration);
  Eigen::VectorXd fast = tr.time * 0.5;  // the same path in half the time: too fast
  EXPECT_EQ(gco::check_rates(fast, tr.positions, tr.velocities, tr.accelerations, v, a, 1e-6).kind,
            gco::RateCheck::Kind::SegmentVelocity);
  Eigen::VectorXd flat = tr.time;
  flat[2] = flat[1];
  EXPECT_THROW(gco::check_rates(flat, tr.positions, tr.velocities, tr.accelerations, v, a, 1e-6),
               std::invalid_argument);
}
