#include <gco/planner.hpp>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"
#include "fixtures.hpp"

#include <cmath>
#include <random>

namespace {

constexpr double kPi = 3.14159265358979323846;

using gco::test::kr120;

/// Four demos on a circle around a vertical axis in front of the robot, its radius shrinking from
/// r to 0 at the shared end (as demos to one target do), the tool tilting from level to `tilt`
/// about x on the way up.
gco::AlignedSet tube(double r, Eigen::Index n, double tilt) {
  gco::AlignedSet set;
  for (int i = 0; i < 4; ++i) {
    const double a = kPi / 2 * i;
    gco::Positions p(n, 3);
    gco::Quaternions q(n, 4);
    for (Eigen::Index s = 0; s < n; ++s) {
      const double u = static_cast<double>(s) / static_cast<double>(n - 1);
      const double radius = r * (1.0 - u);
      p.row(s) << 1.3 + radius * std::cos(a), radius * std::sin(a), 1.7 + 0.5 * u;
      gco::set_quaternion(q, s, Eigen::Quaterniond(Eigen::AngleAxisd(tilt * u, Eigen::Vector3d::UnitX())));
    }
    set.positions.push_back(p);
    set.orientations.push_back(q);
  }
  return set;
}

gco::Pose pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  gco::Pose out;
  out.position = p;
  out.orientation = q;
  return out;
}

gco::Planner planner() { return gco::Planner(kr120(), gco::Scene()); }

}  // namespace

TEST(Adaptation, TranslateMovesEveryDemoEndOntoTheTarget) {
  const auto set = tube(0.05, 50, 0.3);
  const Eigen::Vector3d target(0.9, -0.4, 1.5);
  const auto moved = gco::translate_to_target(set, target);
  ASSERT_EQ(moved.demonstrations(), set.demonstrations());
  for (std::size_t i = 0; i < set.demonstrations(); ++i) {
    EXPECT_LT((moved.positions[i].row(49).transpose() - target).norm(), 1e-12);
    // A rigid translation: every step of the demo is unchanged.
    const gco::Positions d0 = set.positions[i].bottomRows(49) - set.positions[i].topRows(49);
    const gco::Positions d1 = moved.positions[i].bottomRows(49) - moved.positions[i].topRows(49);
    EXPECT_LT((d0 - d1).norm(), 1e-12);
    EXPECT_EQ(moved.orientations[i], set.orientations[i]);
  }
}

TEST(Adaptation, ConnectStartPrependsStraightLinesFromTheStart) {
  const auto set = tube(0.05, 40, 0.3);
  const auto start = pose({1.0, 0.3, 0.9});
  const auto joined = gco::connect_start(set, start, 0.02);
  const Eigen::Index extra = joined.samples() - set.samples();
  ASSERT_GT(extra, 1);
  for (std::size_t i = 0; i < set.demonstrations(); ++i) {
    const auto& p = joined.positions[i];
    EXPECT_LT((p.row(0).transpose() - start.position).norm(), 1e-12);
    EXPECT_EQ(p.bottomRows(set.samples()), set.positions[i]);
    // Points of the line are collinear with the start and the demo's first sample.
    const Eigen::Vector3d dir = (set.positions[i].row(0).transpose() - start.position).normalized();
    for (Eigen::Index k = 1; k < extra; ++k) {
      const Eigen::Vector3d v = p.row(k).transpose() - start.position;
      EXPECT_LT(v.cross(dir).norm(), 1e-9);
    }
    EXPECT_EQ(joined.orientations[i].rows(), p.rows());
  }
}

TEST(Adaptation, RejectsTooFewDemonstrations) {
  auto set = tube(0.05, 20, 0.3);
  set.positions.resize(2);
  set.orientations.resize(2);
  EXPECT_THROW(gco::translate_to_target(set, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(planner().plan(set, pose({1.3, 0, 1.7}), pose({1.3, 0, 2.2})), std::invalid_argument);
}

TEST(Adaptation, RejectsMoreDemonstrationsThanTheBound) {
  // 201 demonstrations: the planner refuses them before connecting or encoding anything.
  auto set = tube(0.05, 20, 0.3);
  const gco::AlignedSet four = set;
  while (set.demonstrations() <= gco::kMaxDemonstrations) {
    set.positions.push_back(four.positions[set.demonstrations() % 4]);
    set.orientations.push_back(four.orientations[set.orientations.size() % 4]);
  }
  ASSERT_EQ(set.demonstrations(), gco::kMaxDemonstrations + 1);
  const std::initializer_list<std::string> message{"planner: demonstrations", "[3, 200]", "got 201"};
  gco::test::expect_invalid([&] { gco::connect_start(set, pose({1.0, 0.3, 0.9}), 0.02); }, message);
  gco::test::expect_invalid([&] { gco::translate_to_target(set, Eigen::Vector3d::Zero()); }, message);
  gco::test::expect_invalid([&] { planner().plan(set, pose({1.3, 0, 1.7}), pose({1.3, 0, 2.2})); },
                            message);
  // At the bound the adaptation works as for four.
  set.positions.pop_back();
  set.orientations.pop_back();
  const auto joined = gco::connect_start(set, pose({1.0, 0.3, 0.9}), 0.02);
  EXPECT_EQ(joined.demonstrations(), gco::kMaxDemonstrations);
  EXPECT_EQ(joined.samples(), gco::connect_start(four, pose({1.0, 0.3, 0.9}), 0.02).samples());
}

TEST(Planner, StartInsideTheCylinderStartsFromItsSection) {
  const auto set = tube(0.06, 200, 0.4);
  gco::PlannerOptions o;
  o.method = gco::Method::GCOT;
  o.validate = false;
  const Eigen::Vector3d p0(1.3 + 0.02, 0.01, 1.7 + 0.5 * 0.25);  // a quarter of the way up
  const auto target = pose({1.3, 0.0, 2.2}, gco::quaternion_at(set.orientations[0], 199));
  const auto plan = planner().plan(set, pose(p0), target, o);
  EXPECT_EQ(plan.start_case, gco::StartCase::InsideCylinder);
  EXPECT_NEAR(static_cast<double>(plan.first_section), 0.25 * 199, 2.0);
  // p0 is joined to its projection onto the section plane (less than half a section away).
  EXPECT_LE(plan.connection, 1);
  EXPECT_LT((plan.poses.front().position - p0).norm(), 1e-12);
  EXPECT_LT((plan.poses[static_cast<std::size_t>(plan.connection)].position - p0).norm(), 2e-3);
  EXPECT_LT((plan.poses.back().position - target.position).norm(), 2e-3);
}

TEST(Planner, CoplanarStartIsConnectedToSectionZero) {
  const auto set = tube(0.05, 150, 0.4);
  gco::PlannerOptions o;
  o.method = gco::Method::GCOT;
  o.validate = false;
  const Eigen::Vector3d target(1.2, 0.1, 2.25);
  const auto moved = gco::translate_to_target(set, target);
  // On section 0's plane (z of the translated start), 0.3 m off the axis.
  const Eigen::Vector3d p0(1.2 + 0.3, 0.1, moved.positions[0](0, 2));
  const auto plan = planner().plan(set, pose(p0), pose(target, gco::quaternion_at(set.orientations[0], 149)), o);
  EXPECT_EQ(plan.start_case, gco::StartCase::Coplanar);
  EXPECT_GT(plan.connection, 1);
  EXPECT_LT((plan.poses.front().position - p0).norm(), 1e-9);
  // After the connection the path is on section 0's boundary, 0.05 m from the axis.
  const Eigen::Vector3d joint = plan.poses[static_cast<std::size_t>(plan.connection)].position;
  EXPECT_NEAR((joint - Eigen::Vector3d(1.2, 0.1, p0.z())).norm(), 0.05, 2e-3);
  EXPECT_NEAR(plan.similarity_ratio, 1.0, 1e-6);
}

TEST(Planner, OutsideStartReencodesWithTheStartAsVertex) {
  const auto set = tube(0.05, 150, 0.4);
  gco::PlannerOptions o;
  o.method = gco::Method::GCOT;
  o.validate = false;
  const Eigen::Vector3d target(1.2, 0.1, 2.25);
  const Eigen::Vector3d p0(1.0, -0.3, 1.45);  // below and beside: not on section 0's plane
  const auto plan = planner().plan(set, pose(p0), pose(target, gco::quaternion_at(set.orientations[0], 149)), o);
  EXPECT_EQ(plan.start_case, gco::StartCase::Outside);
  ASSERT_TRUE(plan.cylinder.has_value());
  EXPECT_GT(plan.cylinder->sections(), 150);
  EXPECT_LT((plan.poses.front().position - p0).norm(), 1e-9);
  EXPECT_LT((plan.poses.back().position - target).norm(), 2e-3);
  // Inside the re-encoded cylinder all the way (the vertex excepted).
  for (std::size_t i = 2; i + 1 < plan.poses.size(); i += 7) {
    EXPECT_TRUE(plan.cylinder->contains(plan.poses[i].position)) << "waypoint " << i;
  }
}

TEST(Planner, GcoFollowsTheCriticalOrientationsAndIkReproducesThePoses) {
  const auto set = tube(0.05, 300, 0.5);
  gco::PlannerOptions o;
  o.method = gco::Method::GCO;
  o.validate = false;
  o.anchor_goal = false;  // the averages alone, to the last section
  o.critical.policy = gco::CriticalPolicy::EverySection;
  const auto target = pose(Eigen::Vector3d(1.3, 0, 2.2), gco::quaternion_at(set.orientations[0], 299));
  auto robot = kr120();
  const auto plan = gco::Planner(robot, gco::Scene()).plan(set, pose({1.33, 0.01, 1.7}), target, o);
  ASSERT_EQ(plan.status, gco::PlanStatus::Ok) << gco::to_string(plan.status);
  ASSERT_EQ(plan.critical_indices.size(), plan.poses.size());
  for (std::size_t i = 0; i < plan.poses.size(); i += 13) {
    // Every demo has the same orientation at a section: the critical one is exactly it.
    const Eigen::Quaterniond want = gco::quaternion_at(set.orientations[0], static_cast<Eigen::Index>(i));
    EXPECT_LT(plan.poses[i].orientation.angularDistance(want), 1e-6);
    const gco::Pose fk = robot.forward_kinematics(Eigen::VectorXd(plan.joints.row(static_cast<Eigen::Index>(i)).transpose()));
    EXPECT_LT((fk.position - plan.poses[i].position).norm(), 1e-5);
    EXPECT_LT(fk.orientation.angularDistance(plan.poses[i].orientation), 1e-4);
  }
}

TEST(Planner, GcSolvesPositionsOnly) {
  const auto set = tube(0.05, 200, 0.5);
  gco::PlannerOptions o;
  o.method = gco::Method::GC;
  o.validate = false;
  auto robot = kr120();
  const auto target = pose(Eigen::Vector3d(1.3, 0, 2.2), gco::quaternion_at(set.orientations[0], 199));
  const auto plan = gco::Planner(robot, gco::Scene()).plan(set, pose({1.31, -0.01, 1.7}), target, o);
  ASSERT_EQ(plan.status, gco::PlanStatus::Ok);
  EXPECT_TRUE(plan.critical_indices.empty());
  for (std::size_t i = 0; i < plan.poses.size(); i += 17) {
    const gco::Pose fk = robot.forward_kinematics(Eigen::VectorXd(plan.joints.row(static_cast<Eigen::Index>(i)).transpose()));
    EXPECT_LT((fk.position - plan.poses[i].position).norm(), 1e-5);
  }
}

TEST(Planner, ValidationReportsTheObstacleOnThePath) {
  const auto set = tube(0.05, 200, 0.3);
  gco::Scene scene;
  gco::OrientedBox wall;
  wall.name = "duct";
  wall.size = Eigen::Vector3d(0.5, 0.5, 0.05);
  wall.pose = pose({1.3, 0.0, 1.95});
  scene.add_obstacle(wall);
  gco::OrientedBox tile;
  tile.name = "tile";
  tile.size = Eigen::Vector3d(0.2, 0.2, 0.01);
  tile.pose = pose({0, 0, 0.005});
  scene.set_carried(tile);
  gco::PlannerOptions o;
  o.method = gco::Method::GCO;
  const auto target = pose(Eigen::Vector3d(1.3, 0, 2.2), gco::quaternion_at(set.orientations[0], 199));
  const auto plan = gco::Planner(kr120(), scene).plan(set, pose({1.3, 0.0, 1.7}), target, o);
  ASSERT_EQ(plan.status, gco::PlanStatus::Collision);
  EXPECT_EQ(plan.collision.first.obstacle, "duct");
  // The tile reaches the duct's underside (z = 1.925 − 0.01) near 45% of the way up.
  const double z = plan.poses[static_cast<std::size_t>(plan.collision.first.waypoint)].position.z();
  EXPECT_NEAR(z, 1.925 - 0.01, 0.02);
  EXPECT_GT(plan.times.validation_ms, 0.0);
}

TEST(Refinement, GuideShiftsTheFirstWaypointTowardTheCorrectiveDemonstration) {
  const auto set = tube(0.05, 150, 0.4);
  gco::PlannerOptions o;
  o.method = gco::Method::GCOT;
  o.validate = false;
  o.anchor_goal = false;  // Eq. 10 alone, to the last section
  o.guide = 2;
  o.shift_ratio = 0.8;
  const Eigen::Vector3d target(1.2, 0.1, 2.25);
  const Eigen::Vector3d p0(1.0, -0.3, 1.45);
  const auto plan = planner().plan(set, pose(p0), pose(target, gco::quaternion_at(set.orientations[0], 149)), o);
  ASSERT_EQ(plan.start_case, gco::StartCase::Outside);
  const auto& gc = *plan.cylinder;
  const Eigen::Vector3d axis = gc.axis().row(1).transpose();
  const Eigen::Vector3d demo = gc.demonstrations().positions[2].row(1).transpose();
  // In the section plane the first waypoint is 0.8 of the way from Γ(1) to the guide.
  const Eigen::Vector2d want = 0.8 * gc.local(1, demo);
  EXPECT_LT((gc.local(1, plan.poses[1].position) - want).norm(), 1e-6);
  EXPECT_LT((gc.local(1, axis)).norm(), 1e-9);
  o.shift_ratio = 1.5;
  EXPECT_THROW(planner().plan(set, pose(p0), pose(target), o), std::invalid_argument);
  o.shift_ratio = 0.5;
  o.guide = 7;
  EXPECT_THROW(planner().plan(set, pose(p0), pose(target), o), std::invalid_argument);
}

/// A tube whose third demonstration also turns about z on the way up: its orientations differ.
gco::AlignedSet tube_with_a_turning_guide() {
  auto set = tube(0.05, 150, 0.4);
  for (Eigen::Index s = 0; s < 150; ++s) {
    const double u = static_cast<double>(s) / 149.0;
    gco::set_quaternion(set.orientations[2], s,
                        Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * u, Eigen::Vector3d::UnitZ())) *
                            gco::quaternion_at(set.orientations[2], s));
  }
  return set;
}

/// Plans with and without follow_guide; checks every reproduced waypoint against Eq. 10 applied
/// at its section and every critical orientation against the geodesic from the average.
void expect_follow_guide(gco::PlannerOptions o, const Eigen::Vector3d& p0, gco::StartCase expected) {
  const auto set = tube_with_a_turning_guide();
  const auto target = pose({1.3, 0.0, 2.2}, gco::quaternion_at(set.orientations[0], 149));
  o.method = gco::Method::GCOT;
  o.validate = false;
  o.anchor_goal = false;  // Eq. 10 alone, to the last section
  o.guide = 2;
  for (const double rho : {0.25, 1.0}) {
    o.shift_ratio = rho;
    o.follow_guide = false;
    const auto paper = planner().plan(set, pose(p0), target, o);
    o.follow_guide = true;
    const auto follow = planner().plan(set, pose(p0), target, o);
    ASSERT_EQ(follow.start_case, expected);
    ASSERT_EQ(follow.critical_indices, paper.critical_indices);  // the same sections are critical
    ASSERT_GT(follow.critical_indices.size(), 5u);
    const auto& gc = *follow.cylinder;
    const auto& demo = gc.demonstrations();
    const Eigen::Index rows = static_cast<Eigen::Index>(follow.poses.size()) - follow.connection;
    const Eigen::Index offset = gc.sections() - rows;
    double worst_position = 0, worst_angle = 0;
    for (Eigen::Index i = 0; i < rows; ++i) {
      const Eigen::Index s = offset + i;
      const Eigen::Vector3d axis = gc.axis().row(s).transpose();
      const Eigen::Vector3d d = demo.positions[2].row(s).transpose();
      const auto& w = follow.poses[static_cast<std::size_t>(follow.connection + i)];
      worst_position = std::max(worst_position, (w.position - (axis + rho * (d - axis))).norm());
    }
    for (const Eigen::Index k : follow.critical_indices) {
      const Eigen::Index s = offset + k - follow.connection;
      const Eigen::Quaterniond mean = paper.poses[static_cast<std::size_t>(k)].orientation;
      const Eigen::Quaterniond got = follow.poses[static_cast<std::size_t>(k)].orientation;
      const Eigen::Quaterniond guide = gco::quaternion_at(demo.orientations[2], s);
      const double whole = mean.angularDistance(guide);
      worst_angle = std::max({worst_angle, std::abs(mean.angularDistance(got) - rho * whole),
                              std::abs(got.angularDistance(guide) - (1 - rho) * whole)});
    }
    EXPECT_LT(worst_position, 1e-9) << "rho " << rho;
    EXPECT_LT(worst_angle, 1e-9) << "rho " << rho;
    if (rho == 1.0) {  // the paper's reading keeps the average: far from the guide near the top
      const std::size_t k = static_cast<std::size_t>(follow.critical_indices.back());
      EXPECT_GT(paper.poses[k].orientation.angularDistance(follow.poses[k].orientation), 0.1);
    }
  }
  // Without a guide the option changes nothing.
  o.guide = -1;
  o.follow_guide = false;
  const auto a = planner().plan(set, pose(p0), target, o);
  o.follow_guide = true;
  const auto b = planner().plan(set, pose(p0), target, o);
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_EQ(a.poses[i].position, b.poses[i].position);
  }
}

TEST(Refinement, FollowGuideFromOutsideEverySection) {
  gco::PlannerOptions o;
  o.critical.policy = gco::CriticalPolicy::EverySection;
  expect_follow_guide(o, {1.0, -0.3, 1.45}, gco::StartCase::Outside);
}

TEST(Refinement, FollowGuideFromInsideNearPlane) {
  gco::PlannerOptions o;  // GCOT's policy: every waypoint near the installation plane
  o.critical.policy = gco::CriticalPolicy::NearPlane;
  o.critical.plane_point = Eigen::Vector3d(1.3, 0.0, 2.2);
  o.critical.component_half_diagonal = 0.2;
  expect_follow_guide(o, {1.31, 0.0, 1.834}, gco::StartCase::InsideCylinder);  // section ~40
}

TEST(Planner, GcFromBelowTheFirstSectionIsOutsideAndStillStartsAtTheStart) {
  const auto set = tube(0.05, 150, 0.4);
  gco::PlannerOptions o;
  o.method = gco::Method::GC;
  o.validate = false;
  const Eigen::Vector3d p0(1.3, 0.0, 1.45);  // 0.25 m below section 0, on the axis line
  const auto plan = planner().plan(set, pose(p0), pose({1.3, 0, 2.2}), o);
  EXPECT_EQ(plan.start_case, gco::StartCase::Outside);
  EXPECT_LT((plan.poses.front().position - p0).norm(), 1e-12);
  EXPECT_GT(plan.connection, 1);
  EXPECT_NEAR(plan.poses[static_cast<std::size_t>(plan.connection)].position.z(), 1.7, 1e-6);
  EXPECT_EQ(plan.first_section, 0);
}

TEST(Planner, RejectsOptionsItWouldOtherwiseIgnore) {
  const auto set = tube(0.05, 60, 0.4);
  gco::PlannerOptions o;
  o.validate = false;
  o.connection_spacing = -1;
  EXPECT_THROW(planner().plan(set, pose({1.3, 0, 1.7}), pose({1.3, 0, 2.2}), o), std::invalid_argument);
  o.connection_spacing = 0;
  o.guide = -3;
  EXPECT_THROW(planner().plan(set, pose({1.3, 0, 1.7}), pose({1.3, 0, 2.2}), o), std::invalid_argument);
  o.guide = -1;
  o.validate = true;  // an empty scene has nothing to validate with
  EXPECT_THROW(planner().plan(set, pose({1.3, 0, 1.7}), pose({1.3, 0, 2.2}), o), std::invalid_argument);
}

TEST(Planner, ValidatesWithItsOwnRobotAndBase) {
  auto robot = kr120();
  gco::Scene scene;
  scene.set_robot(robot);  // the base at the origin
  gco::Pose moved;
  moved.position = Eigen::Vector3d(0.0, 0.0, 0.5);
  robot.set_base_pose(moved);
  const gco::Planner p(robot, scene);
  // The planner's scene now carries the robot it solves for: its links sit 0.5 m higher.
  gco::OrientedBox plate = gco::test::make_box("plate", {0.05, 0.05, 0.05}, robot.link_poses(robot.nominal_configuration()).back().position);
  gco::Scene probe = p.scene();
  probe.add_obstacle(plate);
  EXPECT_TRUE(probe.check_configuration(robot.nominal_configuration()).has_value());
}

TEST(Planner, AdaptiveKeysAreNotSpentWhereTheGoalAnchoringSetsTheOrientation) {
  const auto set = tube(0.05, 300, 0.5);
  gco::PlannerOptions o;
  o.method = gco::Method::GCO;
  o.validate = false;
  o.critical.policy = gco::CriticalPolicy::NearPlane;
  o.critical.spread = gco::Spread::Adaptive;
  o.critical.k = 5;
  o.critical.plane_point = Eigen::Vector3d(0, 0, 2.2);
  o.critical.component_half_diagonal = 1.0;  // every waypoint is near the plane
  o.critical.window = {0.05, 0.3};  // ŝ early: the keys are what the test is about
  // The seat turned 0.1 rad about z from the demos' end: the slerp toward it departs most at the
  // end (a small turn, so the unanchored plan's last step stays within IK's joint step).
  const Eigen::Quaterniond seat =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * gco::quaternion_at(set.orientations[0], 299);
  const auto target = pose(Eigen::Vector3d(1.3, 0, 2.2), seat);
  // Arc length of the plan still to go at each waypoint.
  auto remaining = [](const gco::Plan& plan) {
    std::vector<double> r(plan.poses.size(), 0.0);
    for (std::size_t i = plan.poses.size() - 1; i-- > 0;) {
      r[i] = r[i + 1] + (plan.poses[i + 1].position - plan.poses[i].position).norm();
    }
    return r;
  };
  const double anchored = o.anchor_length + o.anchor_hold;
  auto keys_in_anchored_rows = [&](const gco::Plan& plan) {
    const auto r = remaining(plan);
    int count = 0;
    for (const Eigen::Index i : plan.critical_indices) {
      if (i != plan.insertion && r[static_cast<std::size_t>(i)] < anchored - 0.01) ++count;
    }
    return count;
  };
  const auto plan = planner().plan(set, pose({1.33, 0.01, 1.7}), target, o);
  ASSERT_EQ(plan.status, gco::PlanStatus::Ok) << gco::to_string(plan.status);
  EXPECT_GT(plan.critical_indices.size(), 1u);
  EXPECT_EQ(keys_in_anchored_rows(plan), 0);
  // Without anchoring the same profile ends on that seat, and a key goes to the end.
  o.anchor_goal = false;
  const auto free_plan = planner().plan(set, pose({1.33, 0.01, 1.7}), target, o);
  ASSERT_EQ(free_plan.status, gco::PlanStatus::Ok) << gco::to_string(free_plan.status);
  EXPECT_GT(keys_in_anchored_rows(free_plan), 0);
}
