// The FCL scene against geometry worked out by hand: a T-grid built here (tees as boxes:
// flange 24 mm wide and 2 mm thick with its underside at z = 2.80, web 4 mm up to z = 2.838,
// 600 mm module) and the 595 × 595 × 15 mm tile held at the centre of its underside.
#include <gco/generalized_cylinder.hpp>
#include <gco/scene.hpp>

#include <gtest/gtest.h>

#include "expect_invalid.hpp"
#include "fixtures.hpp"
#include "tube_fixtures.hpp"

#include <array>
#include <cmath>
#include <map>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace {

using gco::OrientedBox;
using gco::Pose;
using gco::Scene;
using gco::test::make_box;

constexpr double kModule = 0.6, kFlangeWidth = 0.024, kFlangeThick = 0.002, kWeb = 0.004;
constexpr double kGridZ = 2.80, kTeeTop = 2.838, kSlabZ = 3.60;
constexpr double kTile = 0.595, kTileThick = 0.015;
constexpr double kDeg = M_PI / 180.0;

/// n × n cells; cell (r, c) is centred at (c·0.6, r·0.6). One flange and one web box per grid line.
std::vector<OrientedBox> t_grid(int n, bool slab = true) {
  std::vector<OrientedBox> boxes;
  const double length = n * kModule + kFlangeWidth;
  const double mid = (n - 1) * kModule / 2;
  for (int k = 0; k <= n; ++k) {
    const double line = (k - 0.5) * kModule;
    const double fz = kGridZ + kFlangeThick / 2, wz = (kGridZ + kFlangeThick + kTeeTop) / 2;
    const double wh = kTeeTop - kGridZ - kFlangeThick;
    // Tees along y at x = line, and along x at y = line.
    boxes.push_back(make_box("flange_x" + std::to_string(k), {kFlangeWidth, length, kFlangeThick},
                             {line, mid, fz}));
    boxes.push_back(make_box("web_x" + std::to_string(k), {kWeb, length, wh}, {line, mid, wz}));
    boxes.push_back(make_box("flange_y" + std::to_string(k), {length, kFlangeWidth, kFlangeThick},
                             {mid, line, fz}));
    boxes.push_back(make_box("web_y" + std::to_string(k), {length, kWeb, wh}, {mid, line, wz}));
  }
  if (slab) boxes.push_back(make_box("slab", {n * kModule + 1, n * kModule + 1, 0.2},
                                     {mid, mid, kSlabZ + 0.1}));
  return boxes;
}

OrientedBox tile_in_tool() {
  return make_box("tile", {kTile, kTile, kTileThick}, {0, 0, kTileThick / 2});
}

Scene grid_scene(int n = 3) {
  Scene s;
  s.add_obstacles(t_grid(n));
  s.set_carried(tile_in_tool());
  return s;
}

Pose pose(Eigen::Vector3d p, Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  Pose out;
  out.position = p;
  out.orientation = q.normalized();
  return out;
}

/// The tool pose that puts the tile's centre at `centre` with orientation q.
Pose tile_centre_at(const Eigen::Vector3d& centre, const Eigen::Quaterniond& q) {
  return pose(centre - q * Eigen::Vector3d(0, 0, kTileThick / 2), q);
}

/// Tilt θ about a horizontal axis at angle β from the x tees; the tile's edge lies along it.
Eigen::Quaterniond tilt(double theta, double beta) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()));
}

TEST(Scene, LevelTilePushedStraightUpThroughACellCollides) {
  const Scene s = grid_scene();
  const Eigen::Vector2d cell(0.6, 0.6);
  std::vector<Pose> path;
  for (int i = 0; i <= 500; ++i) path.push_back(pose({cell.x(), cell.y(), 2.5 + 0.001 * i}));
  // The eroded tile's top (z + 15 mm − 0.5 mm) first passes the flange underside after z = 2.7855.
  const auto discrete = s.sweep_poses(path, false);
  ASSERT_FALSE(discrete.collision_free);
  EXPECT_EQ(discrete.first.waypoint, 286);
  EXPECT_EQ(discrete.first.body, "tile");
  const std::vector<std::string> around = {"flange_x1", "flange_x2", "flange_y1", "flange_y2"};
  EXPECT_NE(std::find(around.begin(), around.end(), discrete.first.obstacle), around.end())
      << discrete.first.obstacle;
  const auto continuous = s.sweep_poses(path, true);
  ASSERT_FALSE(continuous.collision_free);
  EXPECT_EQ(continuous.first.waypoint, 285);
  const double z = 2.5 + 0.001 * (285 + continuous.first.fraction);
  EXPECT_NEAR(z, 2.7855, 1.5e-4);
  EXPECT_LT(continuous.min_distance, 0.0);
  // It collides while the eroded tile overlaps the flange layer (2.80..2.802) in height; above
  // it the 595 mm tile fits between the webs (596 mm apart), but it got there through steel.
  std::vector<Eigen::Index> expected;
  for (int i = 0; i <= 500; ++i) {
    const double zi = 2.5 + 0.001 * i;
    if (zi + kTileThick - 5e-4 > kGridZ && zi + 5e-4 < kGridZ + kFlangeThick) expected.push_back(i);
  }
  EXPECT_EQ(discrete.colliding_waypoints, expected);
}

TEST(Scene, TiltAboutAnAxisParallelToATeeCollidesAtEveryAngle) {
  // To pass, the tile's centre must cross the flange mid-plane; there its chord along the tilt
  // axis is 595 mm long but the opening between flanges is 576 mm. So every such pose collides,
  // whatever the tilt and the horizontal offset (one cell period of offsets suffices).
  const Scene s = grid_scene();
  const double z = kGridZ + kFlangeThick / 2;
  int checked = 0;
  for (double beta : {0.0, 90.0 * kDeg}) {
    for (int a = 0; a <= 18; ++a) {
      const Eigen::Quaterniond q = tilt(a * 5.0 * kDeg, beta);
      for (int ix = -30; ix <= 30; ix += 2) {
        for (int iy = -30; iy <= 30; iy += 2) {
          const Eigen::Vector3d c(0.6 + 0.01 * ix, 0.6 + 0.01 * iy, z);
          ASSERT_TRUE(s.check_pose(tile_centre_at(c, q)).has_value())
              << "tilt " << a * 5 << " deg, beta " << beta / kDeg << ", offset " << ix << "," << iy;
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 2 * 19 * 31 * 31);
}

/// Breadth-first search for a way up through cell (1, 1) at a fixed orientation, over a lattice
/// of tile centres (5 mm laterally, 4 mm vertically). Returns the tool path, empty if none.
std::vector<Pose> search_passage(const Scene& s, const Eigen::Quaterniond& q) {
  // From wholly below the flanges to wholly above the webs: the tile's vertical half extent.
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const double half = 0.5 * (kTile * (std::abs(R(2, 0)) + std::abs(R(2, 1))) + kTileThick * std::abs(R(2, 2)));
  const double z0 = kGridZ - half - 0.004;
  const int nxy = 49;  // offsets −120..120 mm
  const int nz = static_cast<int>(std::ceil((kTeeTop + half + 0.004 - z0) / 0.004)) + 1;
  auto centre = [&](int ix, int iy, int iz) {
    return Eigen::Vector3d(0.6 + 0.005 * (ix - nxy / 2), 0.6 + 0.005 * (iy - nxy / 2),
                           z0 + 0.004 * iz);
  };
  using Node = std::array<int, 3>;
  std::map<Node, Node> parent;
  std::queue<Node> open;
  auto free = [&](const Node& n) { return !s.check_pose(tile_centre_at(centre(n[0], n[1], n[2]), q)); };
  for (int ix = 0; ix < nxy; ++ix)
    for (int iy = 0; iy < nxy; ++iy) {
      const Node n{ix, iy, 0};
      if (free(n)) {
        parent[n] = n;
        open.push(n);
      }
    }
  const std::array<Node, 6> steps = {{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
  while (!open.empty()) {
    const Node n = open.front();
    open.pop();
    if (n[2] == nz - 1) {
      std::vector<Pose> path;
      for (Node m = n;; m = parent[m]) {
        path.insert(path.begin(), tile_centre_at(centre(m[0], m[1], m[2]), q));
        if (parent[m] == m) break;
      }
      return path;
    }
    for (const Node& d : steps) {
      const Node m{n[0] + d[0], n[1] + d[1], n[2] + d[2]};
      if (m[0] < 0 || m[1] < 0 || m[2] < 0 || m[0] >= nxy || m[1] >= nxy || m[2] >= nz) continue;
      if (parent.count(m) || !free(m)) continue;
      parent[m] = n;
      open.push(m);
    }
  }
  return {};
}

TEST(Scene, TiltWithTwistPassesAndSeatsOnTheFlanges) {
  const Scene s = grid_scene();
  // Parallel to a tee: the same search finds no way up.
  EXPECT_TRUE(search_passage(s, tilt(45 * kDeg, 0.0)).empty());
  for (double degrees : {42.0, 45.0, 60.0}) {
    SCOPED_TRACE(degrees);
    // A tilt of 42° or more about an axis 25° off the tees: a way up exists.
    const Eigen::Quaterniond q = tilt(degrees * kDeg, 25 * kDeg);
    std::vector<Pose> path = search_passage(s, q);
    ASSERT_FALSE(path.empty());
    // Then level above the grid (about the tile's centre), move over the cell, lower onto the
    // flanges.
    const Eigen::Vector3d centre = path.back().position + q * Eigen::Vector3d(0, 0, kTileThick / 2);
    for (int i = 1; i <= 20; ++i) {
      path.push_back(tile_centre_at(centre, q.slerp(i / 20.0, Eigen::Quaterniond::Identity())));
    }
    const Eigen::Vector3d level = path.back().position;
    const Eigen::Vector3d over(0.6, 0.6, level.z());
    for (int i = 1; i <= 20; ++i) path.push_back(pose(level + (over - level) * (i / 20.0)));
    const Eigen::Vector3d seated(0.6, 0.6, kGridZ + kFlangeThick);
    for (int i = 1; i <= 40; ++i) path.push_back(pose(over + (seated - over) * (i / 40.0)));
    const auto report = s.sweep_poses(path, true);
    EXPECT_TRUE(report.collision_free) << "waypoint " << report.first.waypoint << " hit "
                                       << report.first.obstacle;
    // Seated, it touches the flanges: distance ~0, no collision within the contact tolerance.
    EXPECT_NEAR(s.distance(path.back()), 0.0, 1e-6);
    // On the way it may graze a flange, but never deeper than the eroded tile allows
    // (the tolerance across a face, √3 × the tolerance at a corner).
    EXPECT_GT(report.min_distance, -std::sqrt(3.0) * s.contact_tolerance());
    EXPECT_LT(report.min_distance, 0.01);
  }
}

TEST(Scene, SweepReportsTheFirstWaypointAndWhatItHit) {
  Scene s;
  s.add_obstacle(make_box("pipe_a", {0.1, 1.0, 0.2}, {1.0, 0.0, 2.0}));
  s.add_obstacle(make_box("pipe_b", {0.1, 1.0, 0.2}, {2.0, 0.0, 2.0}));
  s.set_carried(tile_in_tool());
  std::vector<Pose> path;
  for (int i = 0; i <= 300; ++i) path.push_back(pose({0.01 * i, 0.0, 2.0}));
  // Eroded half width 0.297: touching pipe at x_c when |x − x_c| < 0.05 + 0.297.
  std::vector<Eigen::Index> expected;
  for (int i = 0; i <= 300; ++i) {
    const double x = 0.01 * i;
    if (std::abs(x - 1.0) < 0.347 || std::abs(x - 2.0) < 0.347) expected.push_back(i);
  }
  const auto discrete = s.sweep_poses(path, false);
  EXPECT_FALSE(discrete.collision_free);
  EXPECT_EQ(discrete.first.waypoint, 66);
  EXPECT_EQ(discrete.first.obstacle, "pipe_a");
  EXPECT_EQ(discrete.colliding_waypoints, expected);
  const auto continuous = s.sweep_poses(path, true);
  EXPECT_EQ(continuous.first.waypoint, 65);
  EXPECT_EQ(continuous.first.obstacle, "pipe_a");
  EXPECT_NEAR(0.01 * (65 + continuous.first.fraction), 0.653, 1.5e-4);
  // Continuous adds the segment into each pipe (65 → 66, 165 → 166).
  expected.insert(expected.begin(), 65);
  expected.insert(std::find(expected.begin(), expected.end(), 166), 165);
  EXPECT_EQ(continuous.colliding_waypoints, expected);
  // A single clear waypoint has the analytic clearance.
  EXPECT_NEAR(s.sweep_poses({pose({0.0, 0.0, 2.0})}, true).min_distance, 1.0 - 0.05 - 0.2975, 1e-6);
}

TEST(Scene, ContinuousCatchesWhatDiscreteMissesBetweenWaypoints) {
  Scene s;
  s.add_obstacle(make_box("wire", {0.002, 1.0, 0.002}, {0.75, 0.0, 2.0075}));
  s.add_obstacle(make_box("pole", {0.01, 0.01, 1.0}, {3.35, 0.0, 2.0}));
  s.set_carried(tile_in_tool());
  // Translation: both ends clear of a 2 mm wire that the tile passes through.
  const std::vector<Pose> slide = {pose({0.0, 0.0, 2.0}), pose({1.5, 0.0, 2.0})};
  EXPECT_TRUE(s.sweep_poses(slide, false).collision_free);
  const auto caught = s.sweep_poses(slide, true);
  ASSERT_FALSE(caught.collision_free);
  EXPECT_EQ(caught.first.obstacle, "wire");
  EXPECT_EQ(caught.first.waypoint, 0);
  EXPECT_NEAR(1.5 * caught.first.fraction, 0.75 - 0.001 - 0.297, 2e-4);
  // Rotation in place: a pole 35 mm past the edge is clear level and at 90°, but the corners
  // (0.42 m from the centre) sweep through it at 45°.
  const std::vector<Pose> turn = {
      pose({3.0, 0.0, 2.0}),
      pose({3.0, 0.0, 2.0}, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())))};
  EXPECT_TRUE(s.sweep_poses(turn, false).collision_free);
  const auto turned = s.sweep_poses(turn, true);
  ASSERT_FALSE(turned.collision_free);
  EXPECT_EQ(turned.first.obstacle, "pole");
  // The first contact: the edge's far corner region reaches x = 0.345 from the centre; the
  // half-diagonal projected at angle φ is 0.297·(cos φ + sin φ) = 0.345 ⇒ φ ≈ 6.5°... (any φ
  // strictly between 0 and 45° is right; check the bracket).
  EXPECT_GT(turned.first.fraction, 0.0);
  EXPECT_LT(turned.first.fraction, 0.5);
  // Rotating by 90° about the centre of a square ends where it began: also true continuously
  // with the pole moved out of reach.
  Scene far;
  far.add_obstacle(make_box("pole", {0.01, 0.01, 1.0}, {3.43, 0.0, 2.0}));
  far.set_carried(tile_in_tool());
  EXPECT_TRUE(far.sweep_poses(turn, true).collision_free);
}

TEST(Scene, DistanceMatchesTheGapAndPenetration) {
  const Scene s = grid_scene();
  // Level tile under cell (1, 1), top 85 mm below the flange underside.
  EXPECT_NEAR(s.distance(pose({0.6, 0.6, 2.70})), 0.085, 1e-6);
  EXPECT_FALSE(s.check_pose(pose({0.6, 0.6, 2.70})).has_value());
  // Seated exactly: touching, not colliding.
  const Pose seated = pose({0.6, 0.6, kGridZ + kFlangeThick});
  EXPECT_NEAR(s.distance(seated), 0.0, 1e-6);
  EXPECT_FALSE(s.check_pose(seated).has_value());
  // 0.3 mm into the flanges: inside the tolerance. 1 mm: a collision, depth 1 mm.
  EXPECT_FALSE(s.check_pose(pose({0.6, 0.6, kGridZ + kFlangeThick - 0.0003})).has_value());
  const Pose pressed = pose({0.6, 0.6, kGridZ + kFlangeThick - 0.001});
  ASSERT_TRUE(s.check_pose(pressed).has_value());
  EXPECT_NEAR(s.distance(pressed), -0.001, 1e-6);
  // With no tolerance, the seated tile collides on contact (FCL counts touching).
  Scene strict = s;
  strict.set_contact_tolerance(0.0);
  EXPECT_TRUE(strict.check_pose(pose({0.6, 0.6, kGridZ + kFlangeThick - 1e-4})).has_value());
}

TEST(Scene, SweepMinimumDistanceIsTheMinimumOverWaypoints) {
  // The sweep prunes obstacles farther than its running minimum; it must still agree with
  // one distance() per waypoint, on paths near and through the grid.
  const Scene s = grid_scene();
  for (int k = 0; k < 4; ++k) {
    std::vector<Pose> path;
    double expected = INFINITY;
    for (int i = 0; i < 60; ++i) {
      const double t = i / 59.0;
      const Eigen::Vector3d c(0.3 + 0.6 * t + 0.05 * k, 0.6 + 0.1 * std::sin(6 * t + k),
                              2.55 + 0.04 * k + 0.2 * t);
      path.push_back(tile_centre_at(c, tilt((10 + 10 * k) * kDeg * t, 0.3 * k)));
      expected = std::min(expected, s.distance(path.back()));
    }
    EXPECT_NEAR(s.sweep_poses(path, false).min_distance, expected, 1e-9) << "path " << k;
    EXPECT_NEAR(s.sweep_poses(path, true).min_distance, expected, 1e-9) << "path " << k;
    EXPECT_TRUE(std::isnan(s.sweep_poses(path, true, false).min_distance));
  }
}

TEST(Scene, FiveByFiveGridHasTheExpectedBoxesAndCopiesAreIndependent) {
  Scene s = grid_scene(5);
  EXPECT_EQ(s.obstacles().size(), 6u * 4u + 1u);
  Scene copy = s;
  copy.add_obstacle(make_box("duct", {0.3, 3.0, 0.3}, {1.2, 1.2, 3.2}));
  EXPECT_EQ(s.obstacles().size(), 25u);
  EXPECT_EQ(copy.obstacles().size(), 26u);
  const Pose high = pose({1.2, 1.2, 3.15});
  EXPECT_FALSE(s.check_pose(high).has_value());
  ASSERT_TRUE(copy.check_pose(high).has_value());
  EXPECT_EQ(copy.check_pose(high)->obstacle, "duct");
}

TEST(Scene, RejectsBadInput) {
  Scene s;
  EXPECT_THROW(s.add_obstacle(make_box("neg", {0.1, -0.1, 0.1}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(s.add_obstacle(make_box("", {0.1, 0.1, 0.1}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(s.add_obstacle(make_box("nan", {0.1, 0.1, 0.1}, {std::nan(""), 0, 0})),
               std::invalid_argument);
  s.add_obstacle(make_box("a", {0.1, 0.1, 0.1}, {0, 0, 0}));
  try {
    s.add_obstacles({make_box("b", {0.1, 0.1, 0.1}, {1, 0, 0}), make_box("a", {0.1, 0.1, 0.1}, {2, 0, 0})});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.obstacles().size(), 1u);  // the bad batch left the scene unchanged
  EXPECT_THROW(s.check_pose(pose({1, 1, 1})), std::runtime_error);
  EXPECT_THROW(s.check_configuration(Eigen::VectorXd::Zero(6)), std::runtime_error);
  s.set_carried(tile_in_tool());
  EXPECT_THROW(s.sweep_poses({}), std::invalid_argument);
  Pose bad = pose({1, 1, 1});
  bad.orientation.coeffs() << 0, 0, 0, 3;
  try {
    s.sweep_poses({pose({1, 1, 1}), bad});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("waypoint 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.set_carried(make_box("t", {0.5, 0.5, 0.0}, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(s.set_contact_tolerance(-1e-3), std::invalid_argument);
  EXPECT_THROW(s.set_resolution(0.0), std::invalid_argument);
}

TEST(Scene, AResolutionBelowTheBoundIsAnInvalidArgument) {
  // A continuous sweep bisects down to the resolution: 1e-300 m asked for ~2^64 checks along a
  // contact.
  Scene s;
  for (const double r : {1e-7, 1e-300, 5e-324, 0.0, -1.0, std::nan(""), HUGE_VAL}) {
    gco::test::expect_invalid([&] { s.set_resolution(r); },
                              {"Scene.set_resolution: resolution", ">= 1e-06 m"});
  }
  EXPECT_EQ(s.resolution(), 1e-4);  // unchanged by the rejected values
  // At the bound, a sweep across a box still finds it between two waypoints far apart.
  s.add_obstacle(make_box("post", {0.05, 0.05, 1.0}, {0, 0, 0}));
  s.set_carried(make_box("tile", {0.1, 0.1, 0.01}, {0, 0, 0}));
  s.set_resolution(Scene::kMinResolution);
  EXPECT_EQ(s.resolution(), Scene::kMinResolution);
  const gco::SweepReport hit = s.sweep_poses({pose({-1, 0, 0}), pose({1, 0, 0})}, true, false);
  EXPECT_FALSE(hit.collision_free);
  EXPECT_EQ(hit.first.obstacle, "post");
  EXPECT_GT(hit.first.fraction, 0.0);
  EXPECT_TRUE(s.sweep_poses({pose({-1, 0.5, 0}), pose({1, 0.5, 0})}, true, false).collision_free);
}

}  // namespace

// ---------------------------------------------------------------- the tube check

TEST(TubeCheck, FlagsABoxAcrossTheCylinderAndNotOneBeside) {
  // Four demos on a circle of radius 0.05 around a vertical axis at (0.1, -0.2), z 0 .. 1.5.
  const auto set = gco::tubes::tube(gco::tubes::straight_line(), 4, 151, [](double) { return 0.05; });
  const auto gc = gco::GeneralizedCylinder::encode(set);
  gco::Scene across;
  across.add_obstacle(make_box("beam", {0.5, 0.02, 0.02}, {0.1, -0.2, 0.75}));
  const auto hit = across.check_cylinder(gc);
  ASSERT_FALSE(hit.collision_free);
  for (const auto& c : hit.collisions) {
    EXPECT_EQ(c.obstacle, "beam");
    // Section s lies at z = 0.01 s; the 2 cm beam spans z 0.74 .. 0.76.
    EXPECT_GE(c.section, 73);
    EXPECT_LE(c.section, 76);
  }
  // Beside: 3 cm from the tube's boundary.
  gco::Scene beside;
  beside.add_obstacle(make_box("beam", {0.5, 0.02, 0.02}, {0.1, -0.2 + 0.05 + 0.03 + 0.01, 0.75}));
  EXPECT_TRUE(beside.check_cylinder(gc).collision_free);
  // A box swallowing part of the tube meets it too (solid, not surface, test).
  gco::Scene inside;
  inside.add_obstacle(make_box("room", {1, 1, 0.2}, {0.1, -0.2, 0.3}));
  EXPECT_FALSE(inside.check_cylinder(gc).collision_free);
  EXPECT_THROW(across.check_cylinder(gc, 2), std::invalid_argument);
}
