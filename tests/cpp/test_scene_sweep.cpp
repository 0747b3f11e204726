// Joint sweeps skip waypoints by conservative advancement: checked here against a brute force
// that tests every pair at every waypoint with FCL directly (every waypoint's verdict must be
// the same), and against dense sampling between waypoints (every contact found there must be
// reported by the continuous sweep).
#include <gco/robot.hpp>
#include <gco/scene.hpp>

#include <gtest/gtest.h>

#include "fixtures.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace {

using gco::LinkShape;
using gco::OrientedBox;
using gco::Robot;
using gco::Scene;
using gco::test::kr120;
using gco::test::make_box;
using gco::test::tile_in_tool;

constexpr double kTol = 5e-4;  // the scene's default contact tolerance


/// The scene's contract written out: a body eroded by `erode` on every face, never below half.
std::shared_ptr<fcl::CollisionGeometryd> shape(LinkShape::Kind kind, const Eigen::Vector3d& size,
                                               double erode) {
  auto side = [&](double s) { return std::max(s - 2 * erode, s / 2); };
  auto radius = [&](double r) { return std::max(r - erode, r / 2); };
  switch (kind) {
    case LinkShape::Kind::Box:
      return std::make_shared<fcl::Boxd>(side(size.x()), side(size.y()), side(size.z()));
    case LinkShape::Kind::Cylinder:
      return std::make_shared<fcl::Cylinderd>(radius(size.x()), side(size.y()));
    case LinkShape::Kind::Sphere:
      return std::make_shared<fcl::Sphered>(radius(size.x()));
  }
  return nullptr;
}

struct Body {
  std::shared_ptr<fcl::CollisionGeometryd> eroded, real;
  int link = -1;  ///< collision link index, −1 for the tile
  Eigen::Isometry3d offset;
};

/// Every pair at one configuration, by FCL: the tile and every link shape against every
/// obstacle, the tile against every link but the holding one, links ≥ 2 joints apart.
struct BruteForce {
  const Robot& robot;
  std::vector<OrientedBox> boxes;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> box_shapes;
  std::vector<Body> bodies;
  std::vector<int> joints;
  int holding = -1;

  BruteForce(const Robot& r, const std::vector<OrientedBox>& obstacles, double erode) : robot(r), boxes(obstacles) {
    for (const auto& b : boxes) box_shapes.push_back(std::make_shared<fcl::Boxd>(b.size));
    const OrientedBox t = tile_in_tool();
    bodies.push_back({shape(LinkShape::Kind::Box, t.size, erode), shape(LinkShape::Kind::Box, t.size, 0),
                      -1, t.pose.isometry()});
    const auto links = robot.collision_links();
    for (const auto& s : robot.collision_shapes()) {
      const int link = static_cast<int>(std::find(links.begin(), links.end(), s.link) - links.begin());
      bodies.push_back({shape(s.kind, s.size, erode), shape(s.kind, s.size, 0), link, s.origin.isometry()});
    }
    joints = robot.collision_link_joints();
    holding = static_cast<int>(links.size()) - 1;
  }

  static bool hit(const fcl::CollisionGeometryd& a, const Eigen::Isometry3d& pa,
                  const fcl::CollisionGeometryd& b, const Eigen::Isometry3d& pb) {
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&a, pa, &b, pb, request, result);
    return result.isCollision();
  }

  bool collides(const Eigen::VectorXd& q) const {
    const Eigen::Isometry3d tool = robot.forward_kinematics(q).isometry();
    const auto links = robot.link_poses(q);
    std::vector<Eigen::Isometry3d> world;
    for (const Body& b : bodies) {
      world.push_back((b.link < 0 ? tool : links[static_cast<std::size_t>(b.link)].isometry()) * b.offset);
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t o = 0; o < boxes.size(); ++o) {
        if (hit(*bodies[i].eroded, world[i], *box_shapes[o], boxes[o].pose.isometry())) return true;
      }
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        const int a = bodies[i].link, b = bodies[j].link;
        const bool pair = a < 0 ? b != holding
                                : std::abs(joints[static_cast<std::size_t>(a)] -
                                           joints[static_cast<std::size_t>(b)]) >= 2;
        if (pair && hit(*bodies[i].eroded, world[i], *bodies[j].real, world[j])) return true;
      }
    }
    return false;
  }
};

/// Boxes scattered around the arm (none inside its base), and a ceiling of strips above it.
std::vector<OrientedBox> clutter(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<OrientedBox> out;
  for (int k = 0; k < 30; ++k) {
    Eigen::Vector3d c(2.6 * u(rng), 2.6 * u(rng), 1.4 + 1.2 * u(rng));
    if (c.head<2>().norm() < 0.8) c.x() += 1.2;
    const Eigen::Vector3d size(0.05 + 0.3 * std::abs(u(rng)), 0.05 + 0.3 * std::abs(u(rng)),
                               0.05 + 0.3 * std::abs(u(rng)));
    const Eigen::Quaterniond q = Eigen::Quaterniond(1.0, u(rng), u(rng), u(rng)).normalized();
    out.push_back(make_box("box" + std::to_string(k), size, c, q));
  }
  for (int k = 0; k < 8; ++k) {
    out.push_back(make_box("strip" + std::to_string(k), {5.0, 0.024, 0.04}, {0, -2.1 + 0.6 * k, 2.8}));
  }
  return out;
}

/// A smooth joint path of n waypoints: from a random configuration, a few slow sinusoids.
Eigen::MatrixXd smooth_path(const Robot& robot, std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  Eigen::MatrixXd q(n, robot.dof());
  for (int j = 0; j < robot.dof(); ++j) {
    const double mid = lo(j) + (0.2 + 0.6 * u(rng)) * (hi(j) - lo(j));
    const double amp = 0.6 * u(rng), freq = 0.5 + 2 * u(rng), phase = 6.283 * u(rng);
    const double drift = 0.8 * (u(rng) - 0.5);
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / (n - 1);
      q(i, j) = std::clamp(mid + drift * t + amp * std::sin(6.283 * freq * t + phase), lo(j), hi(j));
    }
  }
  return q;
}

TEST(SceneSweep, EveryWaypointVerdictIsTheBruteForceOne) {
  const Robot robot = kr120();
  std::mt19937_64 rng(11);
  int colliding = 0, clear = 0;
  for (int scene_index = 0; scene_index < 4; ++scene_index) {
    const auto obstacles = clutter(rng);
    Scene scene;
    scene.add_obstacles(obstacles);
    scene.set_carried(tile_in_tool());
    scene.set_robot(robot);
    const BruteForce brute(robot, obstacles, kTol);
    for (int path = 0; path < 5; ++path) {
      const Eigen::MatrixXd q = smooth_path(robot, rng, 400);
      std::vector<Eigen::Index> truth;
      for (Eigen::Index i = 0; i < q.rows(); ++i) {
        if (brute.collides(q.row(i).transpose())) truth.push_back(i);
      }
      const auto report = scene.sweep_joints(q, false, false);
      EXPECT_EQ(report.colliding_waypoints, truth) << "scene " << scene_index << " path " << path;
      EXPECT_EQ(report.collision_free, truth.empty());
      if (!truth.empty()) EXPECT_EQ(report.first.waypoint, truth.front());
      colliding += static_cast<int>(truth.size());
      clear += static_cast<int>(q.rows()) - static_cast<int>(truth.size());
    }
  }
  // The corpus has both, in bulk (else the comparison would say little).
  EXPECT_GT(colliding, 500);
  EXPECT_GT(clear, 500);
}

TEST(SceneSweep, ContinuousReportsEveryContactDenseSamplingFinds) {
  const Robot robot = kr120();
  std::mt19937_64 rng(12);
  const auto obstacles = clutter(rng);
  Scene scene;
  scene.add_obstacles(obstacles);
  scene.set_carried(tile_in_tool());
  scene.set_robot(robot);
  // Penetrations deeper than tolerance + resolution (and a margin) are found between waypoints.
  const BruteForce deep(robot, obstacles, kTol + scene.resolution() + 1e-4);
  int found = 0;
  for (int path = 0; path < 6; ++path) {
    const Eigen::MatrixXd q = smooth_path(robot, rng, 120);  // coarse: contacts between waypoints
    const auto report = scene.sweep_joints(q, true, false);
    const std::set<Eigen::Index> reported(report.colliding_waypoints.begin(),
                                          report.colliding_waypoints.end());
    for (Eigen::Index i = 0; i + 1 < q.rows(); ++i) {
      for (int k = 1; k < 16; ++k) {
        const double t = k / 16.0;
        const Eigen::VectorXd qt = (1 - t) * q.row(i).transpose() + t * q.row(i + 1).transpose();
        if (!deep.collides(qt)) continue;
        ++found;
        EXPECT_TRUE(reported.count(i)) << "path " << path << " segment " << i << " t " << t;
        break;
      }
    }
  }
  EXPECT_GT(found, 20);
}

}  // namespace
