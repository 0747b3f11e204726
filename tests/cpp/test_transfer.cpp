// Transfer motions (OMPL RRT-Connect + simplifier, proven by the continuous sweep): every
// returned path is clear at every sample of a dense re-check (a brute force of single
// configuration checks, independent of the sweep's bisection), runs from start to goal, is
// reproducible from its seed, and the refusals say why.
#include "fixtures.hpp"

#include <gco/scene.hpp>
#include <gco/transfer.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace gco;
using gco::test::make_box;

namespace {

struct Cell {
  Robot robot = test::kr120();
  Scene scene;
  Eigen::VectorXd a, b;
  Cell() {
    scene.set_robot(robot);
    a.resize(6);
    b.resize(6);
    a << 0.9, -1.2, 1.6, 0.0, 0.8, 0.0;   // arm to one side
    b << -0.9, -1.2, 1.6, 0.0, 0.8, 0.0;  // the other
  }
};

/// Every configuration of the path's piecewise-linear interpolation at steps of at most `step`
/// rad (any joint) is clear: the brute force the sweep's verdict is checked against.
bool clear_densely(const Scene& scene, const Eigen::MatrixXd& path, double step) {
  for (Eigen::Index i = 0; i + 1 < path.rows(); ++i) {
    const Eigen::VectorXd a = path.row(i), b = path.row(i + 1);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / step)));
    for (int k = 0; k <= n; ++k) {
      if (scene.check_configuration(a + (b - a) * (double(k) / n))) return false;
    }
  }
  return true;
}

}  // namespace

TEST(Transfer, AroundAWallItIsClearAtEveryDenseSample) {
  Cell c;
  // A wall in front of the robot that the straight joint-space line sweeps the arm through.
  c.scene.add_obstacle(make_box("wall", {0.2, 1.2, 1.4}, {1.5, 0.0, 1.3}));
  ASSERT_FALSE(c.scene.check_configuration(c.a));
  ASSERT_FALSE(c.scene.check_configuration(c.b));
  // the straight line between them is not clear (the brute force says so)
  Eigen::MatrixXd line(2, 6);
  line.row(0) = c.a;
  line.row(1) = c.b;
  ASSERT_FALSE(clear_densely(c.scene, line, 0.002));

  for (std::uint64_t seed : {0u, 1u, 7u}) {
    TransferOptions o;
    o.seed = seed;
    const TransferResult r = plan_transfer(c.scene, c.robot, c.a, c.b, o);
    ASSERT_EQ(r.status, TransferStatus::Ok) << "seed " << seed << ": " << to_string(r.status);
    EXPECT_TRUE(r.sweep.collision_free);
    EXPECT_TRUE(r.path.row(0).transpose().isApprox(c.a, 0));
    EXPECT_TRUE(r.path.row(r.path.rows() - 1).transpose().isApprox(c.b, 0));
    for (Eigen::Index i = 0; i + 1 < r.path.rows(); ++i) {
      EXPECT_LE((r.path.row(i + 1) - r.path.row(i)).cwiseAbs().maxCoeff(), o.waypoint_spacing + 1e-12);
    }
    EXPECT_TRUE(clear_densely(c.scene, r.path, 0.002)) << "seed " << seed;
    EXPECT_LE(r.simplified_states, r.planned_states);
  }
}

TEST(Transfer, TheSameSeedGivesTheSamePath) {
  Cell c;
  c.scene.add_obstacle(make_box("wall", {0.2, 1.2, 1.4}, {1.5, 0.0, 1.3}));
  TransferOptions o;
  o.seed = 42;
  const auto p = plan_transfer(c.scene, c.robot, c.a, c.b, o);
  // another plan in between must not change it (OMPL's generators are seeded per call)
  o.seed = 3;
  (void)plan_transfer(c.scene, c.robot, c.a, c.b, o);
  o.seed = 42;
  const auto q = plan_transfer(c.scene, c.robot, c.a, c.b, o);
  ASSERT_EQ(p.status, TransferStatus::Ok);
  ASSERT_EQ(p.path.rows(), q.path.rows());
  EXPECT_EQ((p.path - q.path).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Transfer, StartOrGoalInCollisionIsNamed) {
  Cell c;
  c.scene.add_obstacle(make_box("post", {0.4, 0.4, 3.0}, {0.0, 0.0, 1.5}));  // through the base
  const auto r = plan_transfer(c.scene, c.robot, c.a, c.b);
  EXPECT_EQ(r.status, TransferStatus::StartInCollision);
  EXPECT_EQ(r.collision.obstacle, "post");
}

TEST(Transfer, BadInputThrows) {
  Cell c;
  Eigen::VectorXd short_q = Eigen::VectorXd::Zero(5);
  EXPECT_THROW(plan_transfer(c.scene, c.robot, short_q, c.b), std::invalid_argument);
  Eigen::VectorXd out = c.a;
  out[1] = 10.0;  // past a2's limit
  EXPECT_THROW(plan_transfer(c.scene, c.robot, out, c.b), std::invalid_argument);
  Eigen::VectorXd nan = c.a;
  nan[0] = std::nan("");
  EXPECT_THROW(plan_transfer(c.scene, c.robot, nan, c.b), std::invalid_argument);
  TransferOptions o;
  o.attempts = 0;
  EXPECT_THROW(plan_transfer(c.scene, c.robot, c.a, c.b, o), std::invalid_argument);
  o = TransferOptions{};
  o.waypoint_spacing = 0.0;
  EXPECT_THROW(o.check(), std::invalid_argument);
  Scene empty;
  EXPECT_THROW(plan_transfer(empty, c.robot, c.a, c.b), std::runtime_error);
}
