// gco::Robot against truths computed here: the KUKA kinematics written out by hand from the
// joint offsets of DESIGN.md (a product of elementary translations and axis rotations), IK
// round trips checked through that independent FK, and hand-built bad inputs.
#include <gco/robot.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <console_bridge/console.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using gco::IkOptions;
using gco::IkStatus;
using gco::Pose;
using gco::Robot;

constexpr double kDeg = M_PI / 180.0;

/// A robot's facts as DESIGN.md states them, typed in independently of the URDF.
struct Arm {
  std::string file;
  // Joint origins (parent frame, no rotation) and axes, a1..a6.
  std::array<Eigen::Vector3d, 6> origin;
  std::array<Eigen::Vector3d, 6> axis;
  Eigen::Vector3d a6_to_tcp;  ///< translation from the a6 frame to tcp (flange + tool)
  std::array<double, 6> lower_deg, upper_deg;
};

Arm kr120() {
  Arm a;
  a.file = "kuka_kr120r2500pro.urdf";
  a.origin = {Eigen::Vector3d(0, 0, 0.675), Eigen::Vector3d(0.35, 0, 0),
              Eigen::Vector3d(1.15, 0, 0), Eigen::Vector3d(1.0, 0, -0.041),
              Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0)};
  a.axis = {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 1, 0),
            Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-1, 0, 0)};
  a.a6_to_tcp = Eigen::Vector3d(0.215 + 0.20, 0, 0);  // flange 0.215, suction tool 0.20
  a.lower_deg = {-185, -155, -130, -350, -130, -350};
  a.upper_deg = {185, 35, 154, 350, 130, 350};
  return a;
}

Arm kr6() {
  Arm a;
  a.file = "kuka_kr6r900sixx.urdf";
  a.origin = {Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0.025, 0, 0),
              Eigen::Vector3d(0.455, 0, 0), Eigen::Vector3d(0, 0, 0.035),
              Eigen::Vector3d(0.42, 0, 0), Eigen::Vector3d(0.08, 0, 0)};
  a.axis = {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 1, 0),
            Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-1, 0, 0)};
  a.a6_to_tcp = Eigen::Vector3d::Zero();  // no tool: tcp = tool0 at the flange = the a6 frame
  a.lower_deg = {-170, -190, -120, -185, -120, -350};
  a.upper_deg = {170, 45, 156, 185, 120, 350};
  return a;
}

/// Hand-written FK: T(o1) R(k1, q1) ... T(o6) R(k6, q6) T(tool) Ry(90°) (tool0 and tcp z = flange x).
Eigen::Isometry3d hand_fk(const Arm& a, const Eigen::VectorXd& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    T.translate(a.origin[i]);
    T.rotate(Eigen::AngleAxisd(q(i), a.axis[i]));
  }
  T.translate(a.a6_to_tcp);
  T.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  return T;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

Eigen::VectorXd random_q(const Robot& r, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(r.dof());
  const auto lo = r.lower_limits(), hi = r.upper_limits();
  for (int i = 0; i < r.dof(); ++i) q(i) = lo(i) + u(rng) * (hi(i) - lo(i));
  return q;
}

void PrintTo(const Arm& a, std::ostream* os) { *os << a.file; }

std::string path_of(const Arm& a) { return std::string(GCO_ASSETS_DIR) + "/urdf/" + a.file; }

class RobotSuite : public ::testing::TestWithParam<Arm> {
 protected:
  void SetUp() override { robot_ = std::make_unique<Robot>(Robot::from_urdf_file(path_of(GetParam()))); }
  std::unique_ptr<Robot> robot_;
};

TEST_P(RobotSuite, JointFactsMatchDesign) {
  const Arm& a = GetParam();
  ASSERT_EQ(robot_->dof(), 6);
  const auto names = robot_->joint_names();
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(names[static_cast<std::size_t>(i)], "joint_a" + std::to_string(i + 1));
    EXPECT_NEAR(robot_->lower_limits()(i), a.lower_deg[static_cast<std::size_t>(i)] * kDeg, 1e-9);
    EXPECT_NEAR(robot_->upper_limits()(i), a.upper_deg[static_cast<std::size_t>(i)] * kDeg, 1e-9);
    EXPECT_GT(robot_->velocity_limits()(i), 0.5);
    EXPECT_TRUE(std::isfinite(robot_->velocity_limits()(i)));
  }
  const Eigen::VectorXd nominal = robot_->nominal_configuration();
  EXPECT_TRUE((nominal.array() >= robot_->lower_limits().array()).all());
  EXPECT_TRUE((nominal.array() <= robot_->upper_limits().array()).all());
}

TEST_P(RobotSuite, ForwardKinematicsAtZeroIsStretchedArm) {
  const Arm& a = GetParam();
  // All joints at zero: every offset adds up along x/z, tool0 z points along world +x.
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  for (const auto& o : a.origin) expected += o;
  expected += a.a6_to_tcp;
  const Pose p = robot_->forward_kinematics(Eigen::VectorXd(Eigen::VectorXd::Zero(6)));
  EXPECT_LT((p.position - expected).norm(), 1e-12);
  const Eigen::Matrix3d R = p.orientation.toRotationMatrix();
  EXPECT_LT((R.col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((R.col(0) - (-Eigen::Vector3d::UnitZ())).norm(), 1e-12);
}

TEST_P(RobotSuite, ForwardKinematicsA1QuarterTurn) {
  const Arm& a = GetParam();
  // a1 turns about −z: +90° sends the stretched arm from +x to −y.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q(0) = M_PI / 2;
  Eigen::Vector3d stretched = Eigen::Vector3d::Zero();
  for (const auto& o : a.origin) stretched += o;
  stretched += a.a6_to_tcp;
  const Pose p = robot_->forward_kinematics(q);
  EXPECT_NEAR(p.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.y(), -stretched.x(), 1e-12);
  EXPECT_NEAR(p.position.z(), stretched.z(), 1e-12);
  EXPECT_LT((p.orientation.toRotationMatrix().col(2) - (-Eigen::Vector3d::UnitY())).norm(), 1e-12);
}

TEST_P(RobotSuite, ForwardKinematicsA2RaisesUpperArm) {
  const Arm& a = GetParam();
  // a2 = −90° (about +y) points the upper arm straight up: the elbow is above the shoulder.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q(1) = -M_PI / 2;
  q(2) = M_PI / 2;  // forearm back to horizontal
  const Eigen::Vector3d shoulder = a.origin[0] + a.origin[1];
  const Eigen::Vector3d elbow = shoulder + Eigen::Vector3d(0, 0, a.origin[2].x());
  const Eigen::Vector3d forearm = a.origin[3] + a.origin[4] + a.origin[5] + a.a6_to_tcp;
  const Pose p = robot_->forward_kinematics(q);
  EXPECT_LT((p.position - (elbow + forearm)).norm(), 1e-12);
}

TEST_P(RobotSuite, ForwardKinematicsMatchesHandProductAtRandomConfigurations) {
  std::mt19937_64 rng(7);
  Eigen::MatrixXd batch(200, 6);
  for (int k = 0; k < 200; ++k) batch.row(k) = random_q(*robot_, rng).transpose();
  const auto poses = robot_->forward_kinematics(batch);
  ASSERT_EQ(poses.size(), 200u);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Isometry3d T = hand_fk(GetParam(), batch.row(k).transpose());
    const Pose& p = poses[static_cast<std::size_t>(k)];
    EXPECT_LT((p.position - T.translation()).norm(), 1e-12);
    EXPECT_LT(angle_between(p.orientation, Eigen::Quaterniond(T.linear())), 1e-10);
    const Pose single = robot_->forward_kinematics(Eigen::VectorXd(batch.row(k).transpose()));
    EXPECT_LT((single.position - p.position).norm(), 1e-15);
  }
}

TEST_P(RobotSuite, BasePoseMovesEverythingRigidly) {
  Robot moved = *robot_;  // a copy shares the model but has its own base
  Pose base;
  base.position = Eigen::Vector3d(1.0, -2.0, 0.5);
  base.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  moved.set_base_pose(base);
  EXPECT_LT(robot_->base_pose().position.norm(), 1e-15);  // the original is untouched
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = random_q(*robot_, rng);
    const Eigen::Isometry3d expected = base.isometry() * hand_fk(GetParam(), q);
    const Pose p = moved.forward_kinematics(q);
    EXPECT_LT((p.position - expected.translation()).norm(), 1e-12);
    EXPECT_LT(angle_between(p.orientation, Eigen::Quaterniond(expected.linear())), 1e-10);
    // IK in the world frame lands on the same world pose.
    const auto r = moved.inverse_kinematics(p, moved.nominal_configuration());
    ASSERT_TRUE(r.ok()) << gco::to_string(r.status);
    const Eigen::Isometry3d back = base.isometry() * hand_fk(GetParam(), r.q);
    EXPECT_LT((back.translation() - p.position).norm(), 1e-6);
  }
}

TEST_P(RobotSuite, JacobianIsTheWorldDerivativeOfTheHandProduct) {
  // Central differences of the independent hand FK under a moved, turned base.
  Robot moved = *robot_;
  Pose base;
  base.position = Eigen::Vector3d(0.4, 0.3, 0.6);
  base.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitZ()));
  moved.set_base_pose(base);
  std::mt19937_64 rng(11);
  const double h = 1e-6;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = random_q(*robot_, rng);
    const Eigen::MatrixXd J = moved.jacobian(q);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), 6);
    for (int j = 0; j < 6; ++j) {
      Eigen::VectorXd a = q, b = q;
      a(j) -= h;
      b(j) += h;
      const Eigen::Isometry3d Ta = base.isometry() * hand_fk(GetParam(), a);
      const Eigen::Isometry3d Tb = base.isometry() * hand_fk(GetParam(), b);
      const Eigen::Vector3d v = (Tb.translation() - Ta.translation()) / (2 * h);
      const Eigen::AngleAxisd w(Tb.linear() * Ta.linear().transpose());
      EXPECT_LT((J.col(j).head<3>() - v).norm(), 1e-7) << "joint " << j;
      EXPECT_LT((J.col(j).tail<3>() - w.angle() * w.axis() / (2 * h)).norm(), 1e-7) << "joint " << j;
    }
    Eigen::MatrixXd Js = J;
    Js.topRows<3>() /= moved.reach();
    const double expected = std::sqrt(std::max(0.0, (Js * Js.transpose()).determinant()));
    EXPECT_NEAR(moved.manipulability(q, moved.reach()), expected, 1e-12 + 1e-9 * expected);
  }
  const Eigen::VectorXd q = robot_->nominal_configuration();
  EXPECT_THROW(moved.manipulability(q, 0.0), std::invalid_argument);
  EXPECT_THROW(moved.manipulability(q, std::nan("")), std::invalid_argument);
  EXPECT_THROW(moved.jacobian(Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

TEST_P(RobotSuite, IkRoundTripTenThousandFromNominal) {
  const auto lo = robot_->lower_limits(), hi = robot_->upper_limits();
  const Eigen::VectorXd seed = robot_->nominal_configuration();
  int converged = 0, within = 0;
  const int n = 10000;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t s : {11u, 12u}) {  // two seeds of the configuration generator
    std::mt19937_64 rng(s);
    for (int k = 0; k < n / 2; ++k) {
      const Eigen::VectorXd q = random_q(*robot_, rng);
      const Eigen::Isometry3d T = hand_fk(GetParam(), q);
      Pose target;
      target.position = T.translation();
      target.orientation = Eigen::Quaterniond(T.linear());
      IkOptions opt;
      opt.seed = static_cast<std::uint64_t>(k);
      const auto r = robot_->inverse_kinematics(target, seed, opt);
      if ((r.q.array() >= lo.array()).all() && (r.q.array() <= hi.array()).all()) ++within;
      if (!r.ok()) continue;
      // Independent check of the answer through the hand-written FK.
      const Eigen::Isometry3d got = hand_fk(GetParam(), r.q);
      const double pe = (got.translation() - target.position).norm();
      const double oe = angle_between(Eigen::Quaterniond(got.linear()), target.orientation);
      EXPECT_LE(pe, 1e-6);
      EXPECT_LE(oe, 1e-5);
      EXPECT_LE(r.position_error, 1e-6);
      if (pe <= 1e-6 && oe <= 1e-5) ++converged;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(within, n) << "every solution must be within limits";
  EXPECT_GE(converged, static_cast<int>(0.995 * n)) << converged << " of " << n;
  RecordProperty("converged", converged);
  std::printf("[ info ] %s: %d/%d converged in %.2f s\n", GetParam().file.c_str(), converged, n,
              seconds);
}

TEST_P(RobotSuite, PositionOnlyIgnoresOrientation) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  IkOptions opt;
  opt.orientation_weight = 0.0;
  int ok = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd q = random_q(*robot_, rng);
    Pose a, b;
    a.position = b.position = hand_fk(GetParam(), q).translation();
    a.orientation = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
    b.orientation = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
    const auto ra = robot_->inverse_kinematics(a, robot_->nominal_configuration(), opt);
    const auto rb = robot_->inverse_kinematics(b, robot_->nominal_configuration(), opt);
    // The orientation of the target must not change anything.
    EXPECT_EQ(ra.status, rb.status);
    EXPECT_LT((ra.q - rb.q).norm(), 1e-12);
    if (ra.ok()) {
      ++ok;
      EXPECT_LE((hand_fk(GetParam(), ra.q).translation() - a.position).norm(), 1e-6);
    }
  }
  EXPECT_GE(ok, 199);
  // A full-pose solve of a target with an arbitrary orientation generally lands elsewhere.
}

TEST_P(RobotSuite, OrientationWeightChangesTheProblem) {
  // With a positive weight the orientation is honoured; scaling the weight does not spoil it.
  std::mt19937_64 rng(5);
  for (double w : {0.3, 1.0, 3.0}) {
    IkOptions opt;
    opt.orientation_weight = w;
    for (int k = 0; k < 50; ++k) {
      const Eigen::VectorXd q = random_q(*robot_, rng);
      const Eigen::Isometry3d T = hand_fk(GetParam(), q);
      Pose t;
      t.position = T.translation();
      t.orientation = Eigen::Quaterniond(T.linear());
      const auto r = robot_->inverse_kinematics(t, robot_->nominal_configuration(), opt);
      ASSERT_TRUE(r.ok()) << "w=" << w << " " << gco::to_string(r.status);
      EXPECT_LE(angle_between(Eigen::Quaterniond(hand_fk(GetParam(), r.q).linear()), t.orientation),
                1e-5);
    }
  }
}

/// A smooth joint-space curve away from the wrist singularity, within limits.
Eigen::MatrixXd smooth_joint_path(const Robot& r, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto lo = r.lower_limits(), hi = r.upper_limits();
  Eigen::MatrixXd q(n, 6);
  Eigen::VectorXd centre(6), amp(6), freq(6), phase(6);
  for (int j = 0; j < 6; ++j) {
    const double range = hi(j) - lo(j);
    centre(j) = lo(j) + range * (0.35 + 0.3 * u(rng));
    amp(j) = range * 0.12 * u(rng);
    freq(j) = 0.5 + 1.5 * u(rng);
    phase(j) = 2 * M_PI * u(rng);
  }
  // Stay clear of the singularities, where the branch is genuinely ambiguous: shoulder bent
  // forward (a2), elbow well bent (a3, stretched near 0 on both arms), wrist a5 well off 0
  // (a4/a6 aligned). These ranges are inside both arms' limits.
  centre(1) = -70 * kDeg;
  amp(1) = 20 * kDeg;
  centre(2) = 60 * kDeg;
  amp(2) = 25 * kDeg;
  centre(4) = 70 * kDeg;
  amp(4) = 25 * kDeg;
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    for (int j = 0; j < 6; ++j) q(i, j) = centre(j) + amp(j) * std::sin(2 * M_PI * freq(j) * s + phase(j));
  }
  return q;
}

TEST_P(RobotSuite, PathIkFollowsSmoothPathWithoutFlips) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Eigen::MatrixXd truth = smooth_joint_path(*robot_, 1500, seed);
    std::vector<Pose> waypoints;
    for (int i = 0; i < truth.rows(); ++i) {
      const Eigen::Isometry3d T = hand_fk(GetParam(), truth.row(i).transpose());
      Pose p;
      p.position = T.translation();
      p.orientation = Eigen::Quaterniond(T.linear());
      waypoints.push_back(p);
    }
    double true_step = 0;
    for (int i = 1; i < truth.rows(); ++i)
      true_step = std::max(true_step, (truth.row(i) - truth.row(i - 1)).cwiseAbs().maxCoeff());
    const auto r = robot_->inverse_kinematics_path(waypoints, truth.row(0).transpose());
    ASSERT_EQ(r.q.rows(), 1500);
    EXPECT_TRUE(r.ok()) << "first failure " << r.first_failure;
    EXPECT_EQ(r.first_failure, -1);
    for (auto s : r.status) EXPECT_EQ(s, IkStatus::Converged);
    EXPECT_LE(r.position_error.maxCoeff(), 1e-6);
    EXPECT_LE(r.orientation_error.maxCoeff(), 1e-5);
    // No flip: the solver stays on the branch of the curve that generated the poses.
    EXPECT_LE(r.max_joint_step, true_step + 1e-4);
    EXPECT_LT((r.q - truth).cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST_P(RobotSuite, PathIkReportsJumps) {
  // Two waypoints a 1.2 rad base turn apart: the wrist centre's azimuth forces a1 to move.
  const Eigen::VectorXd qa = robot_->nominal_configuration();
  Eigen::VectorXd qb = qa;
  qb(0) += 1.2;
  std::vector<Pose> waypoints = {robot_->forward_kinematics(qa), robot_->forward_kinematics(qb)};
  const auto r = robot_->inverse_kinematics_path(waypoints, qa);
  EXPECT_EQ(r.status[0], IkStatus::Converged);
  EXPECT_EQ(r.status[1], IkStatus::Discontinuity);
  EXPECT_EQ(r.first_failure, 1);
  EXPECT_FALSE(r.ok());
  EXPECT_GE(r.max_joint_step, 0.35);
  // The answer is still there to inspect: it reaches the pose.
  EXPECT_LE(r.position_error(1), 1e-6);

  // A tight bound flags every step of an otherwise smooth path.
  const Eigen::MatrixXd truth = smooth_joint_path(*robot_, 50, 9);
  std::vector<Pose> smooth = robot_->forward_kinematics(truth);
  IkOptions tight;
  tight.max_joint_step = 1e-9;
  const auto t = robot_->inverse_kinematics_path(smooth, truth.row(0).transpose(), tight);
  EXPECT_EQ(t.first_failure, 1);
  for (std::size_t i = 1; i < t.status.size(); ++i) EXPECT_EQ(t.status[i], IkStatus::Discontinuity);
}

TEST_P(RobotSuite, UnreachableTargetIsReportedAndWithinLimits) {
  Pose far;
  far.position = Eigen::Vector3d(10.0, 0.0, 1.0);
  const auto r = robot_->inverse_kinematics(far, robot_->nominal_configuration());
  EXPECT_EQ(r.status, IkStatus::Unreachable);
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.position_error, 1.0);
  EXPECT_TRUE((r.q.array() >= robot_->lower_limits().array()).all());
  EXPECT_TRUE((r.q.array() <= robot_->upper_limits().array()).all());
}

TEST_P(RobotSuite, NotConvergedIsNeverSilent) {
  // Too few iterations and no restarts for a far target: the status must say so.
  std::mt19937_64 rng(4);
  IkOptions opt;
  opt.max_iterations = 2;
  opt.restarts = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = random_q(*robot_, rng);
    const Pose target = robot_->forward_kinematics(q);
    const auto r = robot_->inverse_kinematics(target, robot_->nominal_configuration(), opt);
    const Pose reached = robot_->forward_kinematics(r.q);
    const double pe = (reached.position - target.position).norm();
    EXPECT_NEAR(pe, r.position_error, 1e-9);  // the reported residual is the true one
    if (pe > opt.position_tolerance) {
      EXPECT_NE(r.status, IkStatus::Converged);
    }
    EXPECT_LE(r.iterations, 2);
  }
}

TEST_P(RobotSuite, SeedsAreReproducible) {
  std::mt19937_64 rng(8);
  for (int k = 0; k < 20; ++k) {
    const Pose target = robot_->forward_kinematics(random_q(*robot_, rng));
    IkOptions opt;
    opt.seed = 42;
    const auto a = robot_->inverse_kinematics(target, robot_->nominal_configuration(), opt);
    const auto b = robot_->inverse_kinematics(target, robot_->nominal_configuration(), opt);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST_P(RobotSuite, CollisionShapesFollowTheLinks) {
  const auto shapes = robot_->collision_shapes();
  const auto links = robot_->collision_links();
  ASSERT_FALSE(shapes.empty());
  EXPECT_EQ(links.front(), "base_link");
  for (const auto& s : shapes) {
    EXPECT_NE(std::find(links.begin(), links.end(), s.link), links.end()) << s.link;
    EXPECT_GT(s.size(0), 0.0);
  }
  std::mt19937_64 rng(6);
  const Eigen::VectorXd q = random_q(*robot_, rng);
  const auto poses = robot_->link_poses(q);
  ASSERT_EQ(poses.size(), links.size());
  // link_6 sits at the a6 frame of the hand-written chain.
  const Arm& a = GetParam();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    T.translate(a.origin[static_cast<std::size_t>(i)]);
    T.rotate(Eigen::AngleAxisd(q(i), a.axis[static_cast<std::size_t>(i)]));
  }
  const auto it = std::find(links.begin(), links.end(), "link_6");
  ASSERT_NE(it, links.end());
  const Pose& l6 = poses[static_cast<std::size_t>(it - links.begin())];
  EXPECT_LT((l6.position - T.translation()).norm(), 1e-12);
  EXPECT_LT(angle_between(l6.orientation, Eigen::Quaterniond(T.linear())), 1e-10);
  EXPECT_LT(poses.front().position.norm(), 1e-15);  // base_link at the (identity) base
}

TEST_P(RobotSuite, BadInputsThrowNamingTheProblem) {
  auto expect_message = [](auto&& fn, const std::string& fragment) {
    try {
      fn();
      ADD_FAILURE() << "no exception, expected one mentioning '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string path = path_of(GetParam());
  expect_message([] { Robot::from_urdf_file("/nonexistent/robot.urdf"); }, "not found");
  expect_message([] { Robot::from_urdf_string("<robot name='x'><link name='a'/>"); }, "malformed");
  expect_message([] { Robot::from_urdf_string("not xml at all"); }, "malformed");
  expect_message([] { Robot::from_urdf_string(""); }, "malformed");
  expect_message([&] { Robot::from_urdf_file(path, "no_such_link"); }, "no_such_link");
  expect_message([&] { Robot::from_urdf_file(path, "base_link", "no_tip"); }, "no_tip");
  expect_message([&] { Robot::from_urdf_file(path, "flange", "tool0"); }, "no movable joints");
  expect_message([&] { Robot::from_urdf_file(path, "link_3", "link_1"); }, "does not descend");
  const Robot& r = *robot_;
  const Pose target = r.forward_kinematics(r.nominal_configuration());
  expect_message([&] { r.forward_kinematics(Eigen::VectorXd(Eigen::VectorXd::Zero(5))); }, "6 joint values");
  expect_message([&] { r.forward_kinematics(Eigen::MatrixXd(Eigen::MatrixXd::Zero(3, 7))); }, "N x 6");
  Eigen::VectorXd nan_q = Eigen::VectorXd::Zero(6);
  nan_q(2) = std::nan("");
  expect_message([&] { r.forward_kinematics(nan_q); }, "non-finite");
  expect_message([&] { r.inverse_kinematics(target, nan_q); }, "non-finite");
  expect_message([&] { r.inverse_kinematics(target, Eigen::VectorXd::Zero(7)); }, "seed");
  Pose bad = target;
  bad.position.x() = std::nan("");
  expect_message([&] { r.inverse_kinematics(bad, r.nominal_configuration()); }, "non-finite");
  bad = target;
  bad.orientation.coeffs() *= 2.0;
  expect_message([&] { r.inverse_kinematics(bad, r.nominal_configuration()); }, "not unit");
  IkOptions opt;
  opt.max_iterations = 0;
  expect_message([&] { r.inverse_kinematics(target, r.nominal_configuration(), opt); },
                 "max_iterations");
  opt = IkOptions{};
  opt.orientation_weight = -1;
  expect_message([&] { r.inverse_kinematics(target, r.nominal_configuration(), opt); },
                 "orientation_weight");
  expect_message([&] { r.inverse_kinematics_path({}, r.nominal_configuration()); }, "no waypoints");
  Robot copy = r;
  expect_message([&] { copy.set_base_pose(bad); }, "not unit");
}

INSTANTIATE_TEST_SUITE_P(Kuka, RobotSuite, ::testing::Values(kr120(), kr6()),
                         [](const ::testing::TestParamInfo<Arm>& info) {
                           return info.param.file.find("kr120") != std::string::npos ? std::string("KR120")
                                                                                       : std::string("KR6");
                         });

TEST(RobotFromString, FlangeTipKeepsTheToolAsFixedChild) {
  // With the flange as tip, the suction tool is not in the chain but still collides.
  const Robot r = Robot::from_urdf_file(std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf",
                                        "base_link", "flange");
  const auto links = r.collision_links();
  ASSERT_NE(std::find(links.begin(), links.end(), "tool_body"), links.end());
  const Robot full = Robot::from_urdf_file(std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf");
  const Eigen::VectorXd q = full.nominal_configuration();
  const auto pf = r.link_poses(q);
  const auto pt = full.link_poses(q);
  const auto lf = r.collision_links(), lt = full.collision_links();
  const auto i = std::find(lf.begin(), lf.end(), "tool_body") - lf.begin();
  const auto j = std::find(lt.begin(), lt.end(), "tool_body") - lt.begin();
  EXPECT_LT((pf[static_cast<std::size_t>(i)].position - pt[static_cast<std::size_t>(j)].position).norm(), 1e-12);
  // The flange is 0.20 m behind the tcp along the tcp's z.
  const Pose tcp = full.forward_kinematics(q);
  const Pose flange = r.forward_kinematics(q);
  const Eigen::Vector3d z = tcp.orientation.toRotationMatrix().col(2);
  EXPECT_LT((tcp.position - 0.20 * z - flange.position).norm(), 1e-12);
  // ROS-I: tool0 is the flange, with z along the flange's x (outward) and the tcp's orientation.
  const Robot to_tool0 = Robot::from_urdf_file(std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf",
                                               "base_link", "tool0");
  const Pose tool0 = to_tool0.forward_kinematics(q);
  EXPECT_LT((tool0.position - flange.position).norm(), 1e-12);
  EXPECT_LT((tool0.orientation.toRotationMatrix().col(2) -
             flange.orientation.toRotationMatrix().col(0)).norm(), 1e-12);
  EXPECT_LT(tool0.orientation.angularDistance(tcp.orientation), 1e-12);
}

TEST(RobotFromString, PrismaticAndContinuousJointsChain) {
  const std::string xml = R"(<robot name="toy">
    <link name="base_link"/><link name="a"/><link name="tcp"/>
    <joint name="slide" type="prismatic"><parent link="base_link"/><child link="a"/>
      <origin xyz="0 0 1"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
    <joint name="spin" type="continuous"><parent link="a"/><child link="tcp"/>
      <origin xyz="0 0.3 0"/><axis xyz="0 0 1"/></joint>
  </robot>)";
  const Robot r = Robot::from_urdf_string(xml);
  ASSERT_EQ(r.dof(), 2);
  EXPECT_TRUE(std::isinf(r.lower_limits()(1)));
  Eigen::VectorXd q(2);
  q << 0.2, 1.0;
  const Pose p = r.forward_kinematics(q);
  EXPECT_LT((p.position - Eigen::Vector3d(0.2, 0.3, 1.0)).norm(), 1e-12);
  EXPECT_NEAR(p.orientation.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))), 0.0, 1e-12);
  IkOptions opt;
  opt.orientation_weight = 0.0;
  Pose t;
  t.position = Eigen::Vector3d(-0.1, 0.3, 1.0);
  const auto res = r.inverse_kinematics(t, Eigen::VectorXd::Zero(2), opt);
  EXPECT_TRUE(res.ok());
  EXPECT_NEAR(res.q(0), -0.1, 1e-7);
}

// ---------------------------------------------------- urdfdom's messages (issue 26)

/// A URDF urdfdom rejects, with its reason on console_bridge: a revolute joint without limits.
std::string no_limits_urdf(const std::string& joint) {
  return "<robot name='x'><link name='base_link'/><link name='tcp'/><joint name='" + joint +
         "' type='revolute'><parent link='base_link'/><child link='tcp'/>"
         "<axis xyz='0 0 1'/></joint></robot>";
}

/// The message of the std::invalid_argument `call` throws ("" when it throws none).
template <typename Call>
std::string message_of(Call&& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// A console_bridge handler that keeps what it is given (console_bridge serialises the calls).
struct Recorder final : console_bridge::OutputHandler {
  std::vector<std::string> lines;
  void log(const std::string& text, console_bridge::LogLevel, const char*, int) override {
    lines.push_back(text);
  }
};

TEST(RobotFromString, AMalformedUrdfCarriesUrdfdomsReasonOnOneLineAndPrintsNothing) {
  const std::string file = ::testing::TempDir() + "gco_no_limits.urdf";
  std::ofstream(file) << no_limits_urdf("elbow");
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const std::string from_string = message_of([] { Robot::from_urdf_string(no_limits_urdf("elbow")); });
  const std::string from_file = message_of([&] { Robot::from_urdf_file(file); });
  const std::string not_xml = message_of([] { Robot::from_urdf_string("<robot name='x'><link"); });
  const std::string printed = ::testing::internal::GetCapturedStderr() +
                              ::testing::internal::GetCapturedStdout();
  std::remove(file.c_str());
  EXPECT_EQ(printed, "") << "urdfdom printed instead of the exception";
  for (const std::string& m : {from_string, from_file}) {
    EXPECT_NE(m.find("malformed URDF"), std::string::npos) << m;
    EXPECT_NE(m.find("Joint [elbow] is of type REVOLUTE but it does not specify limits"),
              std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_NE(from_file.find(file), std::string::npos) << from_file;
  EXPECT_NE(not_xml.find("malformed URDF: urdfdom: "), std::string::npos) << not_xml;
  EXPECT_EQ(not_xml.find('\n'), std::string::npos) << not_xml;
}

TEST(RobotFromString, TheUsersLogHandlerAndLevelComeBackUntouched) {
  console_bridge::OutputHandler* const original = console_bridge::getOutputHandler();
  const console_bridge::LogLevel level = console_bridge::getLogLevel();
  Recorder mine;
  console_bridge::useOutputHandler(&mine);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // logging off
  const std::string m = message_of([] { Robot::from_urdf_string(no_limits_urdf("wrist")); });
  EXPECT_NE(m.find("Joint [wrist]"), std::string::npos) << m;  // still the reason
  EXPECT_EQ(console_bridge::getOutputHandler(), &mine);
  EXPECT_EQ(console_bridge::getLogLevel(), console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  EXPECT_NO_THROW(Robot::from_urdf_file(std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf"));
  EXPECT_TRUE(mine.lines.empty());  // urdfdom's words went to the exception, none to the handler
  CONSOLE_BRIDGE_logError("after the parse");
  EXPECT_EQ(mine.lines, std::vector<std::string>{"after the parse"});
  console_bridge::useOutputHandler(original);
  console_bridge::setLogLevel(level);
}

TEST(RobotFromString, ConcurrentParsesEachGetTheirOwnReasonAndOtherThreadsLogAsBefore) {
  console_bridge::OutputHandler* const original = console_bridge::getOutputHandler();
  Recorder mine;
  console_bridge::useOutputHandler(&mine);
  std::atomic<bool> parsing{true};
  std::thread noise([&] {  // logs while the others parse: every line reaches `mine`, once
    for (int i = 0; i < 200; ++i) CONSOLE_BRIDGE_logError("noise %d", i);
    while (parsing) CONSOLE_BRIDGE_logError("noise %d", 200);
  });
  std::vector<std::thread> threads;
  std::mutex failures_mutex;
  std::vector<std::string> failures;
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 20; ++k) {
        const std::string joint = "j" + std::to_string(t) + "_" + std::to_string(k);
        const std::string m = message_of([&] { Robot::from_urdf_string(no_limits_urdf(joint)); });
        const auto at = m.find("does not specify limits");
        if (m.find("Joint [" + joint + "]") == std::string::npos || at == std::string::npos ||
            m.find("does not specify limits", at + 1) != std::string::npos) {
          const std::lock_guard<std::mutex> lock(failures_mutex);
          failures.push_back(joint + ": " + m);
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  parsing = false;
  noise.join();
  console_bridge::useOutputHandler(original);
  EXPECT_TRUE(failures.empty()) << failures.front();
  ASSERT_GE(mine.lines.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(mine.lines[static_cast<std::size_t>(i)], "noise " + std::to_string(i));
  for (const std::string& line : mine.lines) EXPECT_EQ(line.rfind("noise ", 0), 0u) << line;
}

TEST(TimeParameterize, StraightLineMatchesTheTrapezoidalOptimum) {
  // A straight joint-space line: the time-optimal profile is the textbook trapezoid (or
  // triangle) of the limiting joint, T = D/v + v/a, or 2·sqrt(D/a) when v is never reached.
  for (const auto& dist : {Eigen::Vector3d(1.0, -0.5, 0.2), Eigen::Vector3d(0.05, 0.02, -0.01)}) {
    const int n = 2000;
    Eigen::MatrixXd q(n, 3);
    for (int i = 0; i < n; ++i) q.row(i) = (dist * (static_cast<double>(i) / (n - 1))).transpose();
    const Eigen::Vector3d vmax(1.0, 2.0, 0.5), amax(3.0, 1.0, 2.0);
    const double vs = vmax.cwiseQuotient(dist.cwiseAbs()).minCoeff();  // path fraction per second
    const double as = amax.cwiseQuotient(dist.cwiseAbs()).minCoeff();
    const double optimum = vs * vs / as < 1.0 ? 1.0 / vs + vs / as : 2.0 * std::sqrt(1.0 / as);
    const Eigen::VectorXd t = gco::time_parameterize(q, vmax, amax);
    EXPECT_NEAR(t(n - 1), optimum, 0.01 * optimum);
  }
}

TEST(TimeParameterize, RespectsVelocityAndAccelerationLimits) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 300;
    Eigen::MatrixXd q(n, 3);
    Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    for (int i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) / (n - 1);
      q.row(i) = (a * std::sin(3 * s) + b * s * s).transpose();
    }
    const Eigen::Vector3d vmax(1.0, 2.0, 0.5), amax(3.0, 1.0, 2.0);
    const Eigen::VectorXd t = gco::time_parameterize(q, vmax, amax);
    ASSERT_EQ(t.size(), n);
    EXPECT_EQ(t(0), 0.0);
    std::vector<Eigen::Vector3d> v(n + 1, Eigen::Vector3d::Zero());  // v[i]: segment i−1
    std::vector<double> vel_ratio(n - 1, 0.0), acc_ratio(n, 0.0);
    for (int i = 0; i + 1 < n; ++i) {
      const double dt = t(i + 1) - t(i);
      ASSERT_GT(dt, 0.0);
      v[static_cast<std::size_t>(i + 1)] = (q.row(i + 1) - q.row(i)).transpose() / dt;
      vel_ratio[static_cast<std::size_t>(i)] =
          v[static_cast<std::size_t>(i + 1)].cwiseAbs().cwiseQuotient(vmax).maxCoeff();
      EXPECT_LE(vel_ratio[static_cast<std::size_t>(i)], 1.0 + 1e-6);
    }
    for (int k = 0; k < n; ++k) {  // waypoint k between segment k−1 (v[k]) and segment k (v[k+1])
      const double left = k > 0 ? t(k) - t(k - 1) : 0.0, right = k + 1 < n ? t(k + 1) - t(k) : 0.0;
      const double span = 0.5 * (left + right);
      const Eigen::Vector3d acc = (v[static_cast<std::size_t>(k + 1)] - v[static_cast<std::size_t>(k)]) / span;
      acc_ratio[static_cast<std::size_t>(k)] = acc.cwiseAbs().cwiseQuotient(amax).maxCoeff();
      EXPECT_LE(acc_ratio[static_cast<std::size_t>(k)], 1.0 + 1e-6);
    }
    // Never faster than the velocity limits alone allow (an independent lower bound).
    double lower_bound = 0.0;
    for (int i = 0; i + 1 < n; ++i)
      lower_bound += (q.row(i + 1) - q.row(i)).transpose().cwiseAbs().cwiseQuotient(vmax).maxCoeff();
    EXPECT_GE(t(n - 1), lower_bound * (1 - 1e-9));
    // Half the speed: exactly twice the time.
    const Eigen::VectorXd slow = gco::time_parameterize(q, vmax, amax, 0.5);
    EXPECT_NEAR(slow(n - 1), 2 * t(n - 1), 1e-6 * t(n - 1));
  }
  EXPECT_THROW(gco::time_parameterize(Eigen::MatrixXd::Zero(3, 2), Eigen::Vector3d::Ones(),
                                      Eigen::Vector3d::Ones()),
               std::invalid_argument);
  EXPECT_THROW(gco::time_parameterize(Eigen::MatrixXd::Zero(3, 2), Eigen::Vector2d(1, 0),
                                      Eigen::Vector2d::Ones()),
               std::invalid_argument);
  EXPECT_THROW(gco::time_parameterize(Eigen::MatrixXd::Zero(3, 2), Eigen::Vector2d::Ones(),
                                      Eigen::Vector2d::Ones(), 0.0),
               std::invalid_argument);
}

TEST(TimedTrajectory, VelocitiesAndAccelerationsOfTheTrapezoid) {
  // A straight joint-space line timed by the trapezoid: at rest at both ends, cruising at the
  // limiting joint's velocity limit in the middle, accelerating at its limit at the start.
  const Eigen::Vector3d dist(1.0, -0.5, 0.2), vmax(1.0, 2.0, 0.5), amax(3.0, 1.0, 2.0);
  const int n = 2000;
  Eigen::MatrixXd q(n, 3);
  for (int i = 0; i < n; ++i) q.row(i) = (dist * (static_cast<double>(i) / (n - 1))).transpose();
  const gco::Trajectory tr = gco::timed_trajectory(q, vmax, amax);
  ASSERT_EQ(tr.time.size(), n);
  EXPECT_EQ(tr.time, gco::time_parameterize(q, vmax, amax));
  EXPECT_EQ(tr.positions, q);
  EXPECT_EQ(tr.velocities.row(0).norm(), 0.0);
  EXPECT_EQ(tr.velocities.row(n - 1).norm(), 0.0);
  // Path rate limited by joint 0 (v 1.0 over 1.0 rad) and joint 1 (a 1.0 over 0.5 rad).
  const double vs = 1.0, as = 2.0;
  const Eigen::Vector3d cruise = dist * vs;
  EXPECT_LT((tr.velocities.row(n / 2).transpose() - cruise).norm(), 1e-6);
  EXPECT_NEAR(tr.accelerations(n / 20, 1), dist(1) * as, 0.02 * std::abs(dist(1) * as));
  for (int k = 0; k < n; ++k) {
    EXPECT_LE(tr.velocities.row(k).cwiseAbs().transpose().cwiseQuotient(vmax).maxCoeff(), 1 + 1e-6);
    EXPECT_LE(tr.accelerations.row(k).cwiseAbs().transpose().cwiseQuotient(amax).maxCoeff(), 1 + 1e-6);
  }
  // The velocities integrate back to the path (trapezoidal rule).
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int k = 0; k + 1 < n; ++k)
    x += 0.5 * (tr.time(k + 1) - tr.time(k)) * (tr.velocities.row(k) + tr.velocities.row(k + 1)).transpose();
  EXPECT_LT((x - dist).norm(), 1e-3);
}

}  // namespace

// The fixed transform between two links of the tool equals what forward kinematics of two
// chains (to each link) says at any configuration: an independent path through the code.
TEST(FixedTransform, AgreesWithForwardKinematicsOfBothLinks) {
  const std::string urdf = std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf";
  const Robot to_tool0 = Robot::from_urdf_file(urdf, "base_link", "tool0");
  const Robot to_tcp = Robot::from_urdf_file(urdf, "base_link", "tcp");
  const Pose t = gco::fixed_transform_from_urdf_file(urdf, "tool0", "tcp");
  EXPECT_NEAR(t.position.z(), 0.2, 1e-12);  // the URDF's tool0-tcp joint: 0.2 m along z
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) {
      std::uniform_real_distribution<double> u(to_tcp.lower_limits()[j], to_tcp.upper_limits()[j]);
      q[j] = u(rng);
    }
    const Pose a = to_tool0.forward_kinematics(q), b = to_tcp.forward_kinematics(q);
    const Eigen::Vector3d p = a.position + a.orientation * t.position;
    EXPECT_LT((p - b.position).norm(), 1e-12);
    EXPECT_LT((a.orientation * t.orientation).angularDistance(b.orientation), 1e-12);
  }
  // the inverse direction, and a link to itself
  const Pose back = gco::fixed_transform_from_urdf_file(urdf, "tcp", "tool0");
  EXPECT_NEAR(back.position.z(), -0.2, 1e-12);
  EXPECT_LT(gco::fixed_transform_from_urdf_file(urdf, "tcp", "tcp").position.norm(), 1e-15);
}

TEST(FixedTransform, AMovableJointOrAnUnknownLinkIsNamed) {
  const std::string urdf = std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf";
  try {
    gco::fixed_transform_from_urdf_file(urdf, "link_5", "tcp");
    FAIL() << "a revolute joint passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint_a6"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gco::fixed_transform_from_urdf_file(urdf, "nope", "tcp"), std::invalid_argument);
  EXPECT_THROW(gco::fixed_transform_from_urdf_file("/nonexistent.urdf", "tool0", "tcp"),
               std::invalid_argument);
}
