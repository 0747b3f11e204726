// The scene with the robot's link shapes: FK places them, the scene reports which link hit
// what, and joint sweeps check between waypoints.
#include <gco/planner.hpp>
#include <gco/robot.hpp>
#include <gco/scene.hpp>

#include <gtest/gtest.h>

#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace {

using gco::OrientedBox;
using gco::Pose;
using gco::Robot;
using gco::Scene;
using gco::test::make_box;
using gco::test::kr120;
using gco::test::tile_in_tool;


Eigen::Vector3d shape_centre(const Robot& robot, const Eigen::VectorXd& q, const gco::LinkShape& s) {
  const auto links = robot.collision_links();
  const auto poses = robot.link_poses(q);
  const auto k = static_cast<std::size_t>(std::find(links.begin(), links.end(), s.link) - links.begin());
  return poses[k].isometry() * s.origin.position;
}

TEST(SceneRobot, EveryLinkShapeIsPlacedByForwardKinematics) {
  const Robot robot = kr120();
  const Eigen::VectorXd q = robot.nominal_configuration();
  const auto shapes = robot.collision_shapes();
  ASSERT_FALSE(shapes.empty());
  const auto links = robot.collision_links();
  for (const auto& s : shapes) {
    Scene scene;
    scene.set_robot(robot);
    scene.add_obstacle(make_box("probe", {0.01, 0.01, 0.01}, shape_centre(robot, q, s)));
    const auto hit = scene.check_configuration(q);
    ASSERT_TRUE(hit.has_value()) << s.link;
    EXPECT_EQ(hit->obstacle, "probe");
    EXPECT_NE(std::find(links.begin(), links.end(), hit->body), links.end()) << hit->body;
    EXPECT_LT(scene.distance_configuration(q), 0.0) << s.link;
  }
  // Far above anything the arm reaches at this pose: clear, with positive clearance.
  Scene clear;
  clear.set_robot(robot);
  clear.add_obstacle(make_box("probe", {0.01, 0.01, 0.01}, {0, 0, 6.0}));
  EXPECT_FALSE(clear.check_configuration(q).has_value());
  EXPECT_GT(clear.distance_configuration(q), 1.0);
}

TEST(SceneRobot, CarriedTileFollowsTheToolAndAgreesWithPoseChecks) {
  const Robot robot = kr120();
  std::mt19937_64 rng(4);
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // A tiny probe inside the tile, away from the suction cup: only the tile can hit it.
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) q[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
    const Pose tool = robot.forward_kinematics(q);
    Scene scene;
    scene.set_robot(robot);
    scene.set_carried(tile_in_tool());
    scene.add_obstacle(make_box("probe", {0.005, 0.005, 0.005},
                                tool.isometry() * Eigen::Vector3d(0.25, -0.25, 0.0075)));
    const auto hit = scene.check_configuration(q);
    if (hit && hit->body != "tile") continue;  // a link got there first: legal, not this test
    ASSERT_TRUE(hit.has_value()) << "sample " << i;
    EXPECT_TRUE(scene.check_pose(tool).has_value());
  }
  // Against a grid overhead, the tile part of check_configuration is check_pose at FK(q).
  Scene grid;
  for (int k = 0; k <= 4; ++k) {
    grid.add_obstacle(make_box("flange_x" + std::to_string(k), {0.024, 2.4, 0.002},
                               {0.6 * k - 1.2, 0.0, 2.801}));
    grid.add_obstacle(make_box("flange_y" + std::to_string(k), {2.4, 0.024, 0.002},
                               {0.0, 0.6 * k - 1.2, 2.801}));
  }
  grid.set_carried(tile_in_tool());
  Scene with_robot = grid;
  with_robot.set_robot(robot);
  int tile_hits = 0;
  for (int i = 0; i < 300; ++i) {
    Eigen::VectorXd q(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) q[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
    const bool tile_hit = grid.check_pose(robot.forward_kinematics(q)).has_value();
    const auto full = with_robot.check_configuration(q);
    if (tile_hit) {
      EXPECT_TRUE(full.has_value());
      ++tile_hits;
    }
    if (full && full->body == "tile" && full->kind == gco::CollisionKind::Obstacle) {
      EXPECT_TRUE(tile_hit);
    }
  }
  EXPECT_GT(tile_hits, 0);
}

TEST(SceneRobot, ContinuousJointSweepCatchesAPlateBetweenWaypoints) {
  const Robot robot = kr120();
  Eigen::VectorXd q0 = robot.nominal_configuration();
  Eigen::VectorXd q1 = q0;
  q1[0] += M_PI / 3;  // a1 swings the arm through 60°
  const Eigen::VectorXd mid = (q0 + q1) / 2;
  // A thin radial plate where the arm passes half-way (the elbow's azimuth at the midpoint).
  const Eigen::Vector3d elbow = robot.link_poses(mid)[3].position;
  const double azimuth = std::atan2(elbow.y(), elbow.x());
  const double r = std::hypot(elbow.x(), elbow.y());
  const Eigen::Quaterniond q_plate(Eigen::AngleAxisd(azimuth, Eigen::Vector3d::UnitZ()));
  Scene scene;
  scene.set_robot(robot);
  scene.add_obstacle(make_box("plate", {0.4, 0.002, 4.0},
                              Eigen::Vector3d(r * std::cos(azimuth), r * std::sin(azimuth), 2.0),
                              q_plate));
  Eigen::MatrixXd path(2, robot.dof());
  path.row(0) = q0.transpose();
  path.row(1) = q1.transpose();
  ASSERT_TRUE(scene.sweep_joints(path, false).collision_free) << "the ends must be clear";
  const auto report = scene.sweep_joints(path, true);
  ASSERT_FALSE(report.collision_free);
  EXPECT_EQ(report.first.obstacle, "plate");
  EXPECT_EQ(report.first.waypoint, 0);
  EXPECT_GT(report.first.fraction, 0.1);
  EXPECT_LT(report.first.fraction, 0.6);
  // Densely sampled discrete sweep agrees that the motion collides.
  Eigen::MatrixXd dense(201, robot.dof());
  for (int i = 0; i <= 200; ++i) dense.row(i) = (q0 + (q1 - q0) * (i / 200.0)).transpose();
  EXPECT_FALSE(scene.sweep_joints(dense, false).collision_free);
  // Without the plate the same motion is clear.
  Scene empty;
  empty.set_robot(robot);
  empty.add_obstacle(make_box("far", {0.1, 0.1, 0.1}, {0, 0, 8.0}));
  const auto clear = empty.sweep_joints(path, true);
  EXPECT_TRUE(clear.collision_free);
  EXPECT_TRUE(clear.colliding_waypoints.empty());
  EXPECT_GT(clear.min_distance, 1.0);
}

TEST(SceneRobot, RejectsWrongJointVectors) {
  Scene scene;
  scene.set_robot(kr120());
  EXPECT_TRUE(scene.has_robot());
  try {
    scene.check_configuration(Eigen::VectorXd::Zero(5));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("6 joints"), std::string::npos) << e.what();
  }
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(6);
  nan[2] = std::nan("");
  EXPECT_THROW(scene.check_configuration(nan), std::invalid_argument);
  EXPECT_THROW(scene.sweep_joints(Eigen::MatrixXd::Zero(3, 7)), std::invalid_argument);
  EXPECT_THROW(scene.sweep_joints(Eigen::MatrixXd::Zero(0, 6)), std::invalid_argument);
  scene.clear_robot();
  EXPECT_THROW(scene.check_configuration(Eigen::VectorXd::Zero(6)), std::runtime_error);
}

}  // namespace

// ---------------------------------------------------------------- the robot against itself

namespace {

/// Independent truth: is world point x inside a link shape by more than `margin`?
bool inside_shape(const Robot& robot, const Eigen::VectorXd& q, const gco::LinkShape& s,
                  const Eigen::Vector3d& x, double margin) {
  const auto links = robot.collision_links();
  const auto poses = robot.link_poses(q);
  const auto k = static_cast<std::size_t>(std::find(links.begin(), links.end(), s.link) - links.begin());
  const Eigen::Vector3d local = (poses[k].isometry() * s.origin.isometry()).inverse() * x;
  switch (s.kind) {
    case gco::LinkShape::Kind::Box:
      return (s.size / 2 - local.cwiseAbs()).minCoeff() > margin;
    case gco::LinkShape::Kind::Cylinder:
      return s.size.x() - local.head<2>().norm() > margin && s.size.y() / 2 - std::abs(local.z()) > margin;
    case gco::LinkShape::Kind::Sphere:
      return s.size.x() - local.norm() > margin;
  }
  return false;
}

/// Points on the tile's two large faces (11 × 11 each), world frame, at tool pose `tool`.
std::vector<Eigen::Vector3d> tile_points(const Pose& tool) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 10; ++j) {
      for (double z : {0.0, 0.015}) {
        out.push_back(tool.isometry() * Eigen::Vector3d(-0.2975 + 0.0595 * i, -0.2975 + 0.0595 * j, z));
      }
    }
  }
  return out;
}

bool tile_inside(const Robot& robot, const Eigen::VectorXd& q, const std::string& link, double margin) {
  const auto points = tile_points(robot.forward_kinematics(q));
  for (const auto& s : robot.collision_shapes()) {
    if (s.link != link) continue;
    for (const auto& x : points) {
      if (inside_shape(robot, q, s, x, margin)) return true;
    }
  }
  return false;
}

}  // namespace

TEST(SceneRobot, TileInsideTheForearmIsCaught) {
  const Robot robot = kr120();
  Scene scene;
  scene.set_robot(robot);
  scene.set_carried(tile_in_tool());
  EXPECT_EQ(scene.holding_links(), (std::vector<std::string>{"tool_body"}));
  // Fold the wrist back over the forearm until the tile's points are 5 mm inside link_3.
  const Eigen::VectorXd q0 = robot.nominal_configuration();
  Eigen::VectorXd q = q0;
  bool found = false;
  for (double a5 = 1.2; a5 <= 2.26 && !found; a5 += 0.02) {
    for (double a6 = 0.0; a6 <= 1.6 && !found; a6 += 0.1) {
      q = q0;
      q[4] = a5;
      q[5] = a6;
      found = tile_inside(robot, q, "link_3", 5e-3);
    }
  }
  ASSERT_TRUE(found) << "no configuration folds the tile into link_3";
  const auto hit = scene.check_configuration(q);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->body, "tile");
  EXPECT_EQ(hit->kind, gco::CollisionKind::Robot);
  // Sweeps see it: at the waypoint, and on the way from the unfolded wrist (where folding the
  // wrist may first meet the arm itself).
  const auto at_q = scene.sweep_joints(q.transpose(), false, false);
  ASSERT_FALSE(at_q.collision_free);
  EXPECT_EQ(at_q.first.kind, gco::CollisionKind::Robot);
  Eigen::MatrixXd path(2, robot.dof());
  path.row(0) = q0.transpose();
  path.row(1) = q.transpose();
  const auto report = scene.sweep_joints(path, true, false);
  ASSERT_FALSE(report.collision_free);
  EXPECT_NE(report.first.kind, gco::CollisionKind::Obstacle);
  EXPECT_TRUE(scene.check_configuration(q0) == std::nullopt);
  // A planner asked to start there says the start is impossible, and why.
  const gco::Planner planner(robot, scene);
  const gco::StartCheck start = planner.check_start(robot.forward_kinematics(q), {}, q);
  ASSERT_TRUE(start.ik.ok());
  EXPECT_FALSE(start.possible());
  ASSERT_TRUE(start.robot_contact.has_value());
  EXPECT_EQ(start.robot_contact->kind, gco::CollisionKind::Robot);
  EXPECT_TRUE(planner.check_start(robot.forward_kinematics(q0), {}, q0).possible());
  // The old pair set (obstacles only) does not see it.
  scene.set_robot_checks(false);
  EXPECT_FALSE(scene.check_configuration(q).has_value());
}

TEST(SceneRobot, EveryTileInRobotVerdictAgreesWithPointSampling) {
  // Random configurations: where the sampled tile points are 5 mm inside a non-holding link,
  // the scene must say so; where the scene says "robot", the tile must really be within a few
  // mm of that link (sampled points within 2 cm, the sampling pitch).
  const Robot robot = kr120();
  Scene scene;
  scene.set_robot(robot);
  scene.set_carried(tile_in_tool());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  int inside = 0, reported = 0;
  for (int i = 0; i < 400; ++i) {
    Eigen::VectorXd q(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) q[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
    const auto hit = scene.check_configuration(q);
    bool truth = false;
    for (const auto& link : robot.collision_links()) {
      if (link != "tool_body" && tile_inside(robot, q, link, 5e-3)) truth = true;
    }
    if (truth) {
      ++inside;
      ASSERT_TRUE(hit.has_value()) << "sample " << i;
    }
    if (hit && hit->kind == gco::CollisionKind::Robot) {
      ++reported;
      EXPECT_TRUE(tile_inside(robot, q, hit->obstacle, -0.02)) << "sample " << i << " " << hit->obstacle;
    }
  }
  EXPECT_GT(inside, 5);  // the property was exercised
  EXPECT_GE(reported, inside);
}

TEST(SceneRobot, AdjacentLinksTouchingAtTheirJointAreNotSelfCollisions) {
  const Robot robot = kr120();
  const auto joints = robot.collision_link_joints();
  const auto links = robot.collision_links();
  ASSERT_EQ(joints.size(), links.size());
  // link_3's forearm cylinder reaches 5 mm into link_4's at the a4 joint (by the URDF), in
  // every configuration: adjacent, so never reported.
  const auto at = [&](const std::string& l) {
    return joints[static_cast<std::size_t>(std::find(links.begin(), links.end(), l) - links.begin())];
  };
  EXPECT_EQ(at("link_4") - at("link_3"), 1);
  EXPECT_EQ(at("tool_body"), at("link_6"));  // rigidly joined through the flange
  Scene scene;
  scene.set_robot(robot);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const Eigen::VectorXd q0 = robot.nominal_configuration();
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd q = q0;
    q[3] = u(rng);  // a4 spins the overlap about the shared axis
    const auto hit = scene.check_configuration(q);
    EXPECT_FALSE(hit.has_value()) << (hit ? hit->body + " in " + hit->obstacle : "");
  }
}

TEST(SceneRobot, TheWristFoldedIntoTheUpperArmIsASelfCollision) {
  const Robot robot = kr120();
  Scene scene;
  scene.set_robot(robot);
  // Independent truth: sample points of link_4's shapes (a 5 × 5 × 5 grid in each box, the
  // axis of each cylinder) inside link_2 by 5 mm.
  const auto shapes = robot.collision_shapes();
  const auto links = robot.collision_links();
  auto folded_in = [&](const Eigen::VectorXd& q) {
    const auto poses = robot.link_poses(q);
    const auto k = static_cast<std::size_t>(std::find(links.begin(), links.end(), "link_4") - links.begin());
    for (const auto& s : shapes) {
      if (s.link != "link_4") continue;
      std::vector<Eigen::Vector3d> local;
      for (int i = 0; i <= 4; ++i) {
        for (int j = 0; j <= 4; ++j) {
          for (int l = 0; l <= 4; ++l) {
            const Eigen::Vector3d f(i / 4.0 - 0.5, j / 4.0 - 0.5, l / 4.0 - 0.5);
            if (s.kind == gco::LinkShape::Kind::Box) local.push_back(f.cwiseProduct(s.size));
            if (s.kind == gco::LinkShape::Kind::Cylinder && i == 2 && j == 2) {
              local.push_back(Eigen::Vector3d(0, 0, f.z() * s.size.y()));
            }
          }
        }
      }
      for (const auto& p : local) {
        const Eigen::Vector3d x = poses[k].isometry() * s.origin.isometry() * p;
        for (const auto& other : shapes) {
          if (other.link == "link_2" && inside_shape(robot, q, other, x, 5e-3)) return true;
        }
      }
    }
    return false;
  };
  int folded = 0;
  Eigen::VectorXd q = robot.nominal_configuration();
  for (double a3 = 2.5; a3 <= robot.upper_limits()[2]; a3 += 0.01) {
    for (double a4 = -3.0; a4 <= 3.0; a4 += 0.25) {
      q[2] = a3;
      q[3] = a4;
      if (!folded_in(q)) continue;
      ++folded;
      const auto hit = scene.check_configuration(q);
      ASSERT_TRUE(hit.has_value()) << a3 << " " << a4;
      EXPECT_EQ(hit->kind, gco::CollisionKind::Self);
    }
  }
  EXPECT_GT(folded, 0);
}

// ---------------------------------------------------------------- room at the start

namespace {

/// A 50 x 50 x 10 mm plate held at the tool, its face `gap` (m) from the side of link_3's
/// forearm cylinder at q, parallel to it: the real distance between the two is `gap`.
OrientedBox plate_beside_forearm(const Robot& robot, const Eigen::VectorXd& q, double gap) {
  const auto shapes = robot.collision_shapes();
  const auto s = *std::find_if(shapes.begin(), shapes.end(), [](const gco::LinkShape& x) {
    return x.link == "link_3" && x.kind == gco::LinkShape::Kind::Cylinder;
  });
  const auto links = robot.collision_links();
  const auto k = static_cast<std::size_t>(std::find(links.begin(), links.end(), "link_3") - links.begin());
  const Eigen::Isometry3d cylinder = robot.link_poses(q)[k].isometry() * s.origin.isometry();
  // The plate's z along the cylinder's y (a radial direction), centred over the axis' middle.
  Eigen::Isometry3d plate = Eigen::Isometry3d::Identity();
  plate.linear() << cylinder.linear().col(0), cylinder.linear().col(2), cylinder.linear().col(1);
  plate.linear().col(1) = plate.linear().col(2).cross(plate.linear().col(0));
  plate.translation() = cylinder * Eigen::Vector3d(0, s.size.x() + gap + 0.005, 0);
  const Eigen::Isometry3d in_tool = robot.forward_kinematics(q).isometry().inverse() * plate;
  return make_box("plate", {0.05, 0.05, 0.01}, in_tool.translation(),
                  Eigen::Quaterniond(in_tool.linear()));
}

}  // namespace

TEST(SceneRobot, StartClearanceKeepsTheCarriedComponentOffTheArm) {
  const Robot robot = kr120();
  const Eigen::VectorXd q = robot.nominal_configuration();
  for (const double gap : {1e-3, 3e-3}) {
    Scene scene;
    scene.set_robot(robot);
    scene.set_carried(plate_beside_forearm(robot, q, gap));
    EXPECT_FALSE(scene.check_configuration(q).has_value()) << "gap " << gap;  // no penetration
    const auto within = scene.check_robot_clearance(q, 2e-3);
    EXPECT_EQ(within.has_value(), gap < 2e-3) << "gap " << gap;
    if (within) {
      EXPECT_EQ(within->kind, gco::CollisionKind::Robot);
      EXPECT_EQ(within->obstacle, "link_3");
    }
    EXPECT_FALSE(scene.check_robot_clearance(q, 0.5e-3).has_value()) << "gap " << gap;
    // The planner's start check applies PlannerOptions::start_clearance.
    const gco::Planner planner(robot, scene);
    gco::PlannerOptions options;
    EXPECT_EQ(planner.check_start(robot.forward_kinematics(q), options, q).possible(), gap > 2e-3);
    options.start_clearance = 0.0;
    EXPECT_TRUE(planner.check_start(robot.forward_kinematics(q), options, q).possible());
  }
  Scene scene;
  scene.set_robot(robot);
  EXPECT_THROW(scene.check_robot_clearance(q, -1e-3), std::invalid_argument);
  EXPECT_THROW(scene.check_robot_clearance(q, std::nan("")), std::invalid_argument);
  gco::PlannerOptions bad;
  bad.start_clearance = 0.2;
  EXPECT_THROW(bad.check(), std::invalid_argument);
}
