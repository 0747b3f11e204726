// gco::Robot's own Eigen chain against KDL, the reference: a KDL chain is built here from the
// same URDF (urdfdom), for the tip and for every collision link, and KDL's recursive FK solver
// evaluates it. Also: IK results depend only on their inputs (threads, call history).
#include <gco/robot.hpp>

#include "fixtures.hpp"

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using gco::Pose;
using gco::Robot;

std::string kr120_path() { return std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf"; }

urdf::ModelInterfaceSharedPtr parse(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return urdf::parseURDF(ss.str());
}

KDL::Frame frame_of(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

/// The KDL chain base → link as kdl_parser builds it: a segment per URDF joint, the joint at the
/// joint origin with its axis in the parent frame.
KDL::Chain kdl_chain(const urdf::ModelInterface& model, const std::string& base,
                     const std::string& link) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (auto l = model.getLink(link); l->name != base; l = l->getParent()) joints.push_back(l->parent_joint);
  KDL::Chain chain;
  for (auto it = joints.rbegin(); it != joints.rend(); ++it) {
    const auto& j = *it;
    const KDL::Frame F = frame_of(j->parent_to_joint_origin_transform);
    const KDL::Vector axis = F.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint joint(j->name, KDL::Joint::None);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS)
      joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::RotAxis);
    if (j->type == urdf::Joint::PRISMATIC) joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::TransAxis);
    chain.addSegment(KDL::Segment(j->child_link_name, joint, F));
  }
  return chain;
}

/// KDL FK of `chain` at the first chain.getNrOfJoints() values of q, in the world (base pose).
Eigen::Isometry3d kdl_fk(const KDL::Chain& chain, const Eigen::VectorXd& q, const Pose& base) {
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray jq(chain.getNrOfJoints());
  jq.data = q.head(chain.getNrOfJoints());
  KDL::Frame F;
  EXPECT_GE(fk.JntToCart(jq, F), 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    T.translation()(i) = F.p(i);
    for (int k = 0; k < 3; ++k) T.linear()(i, k) = F.M(i, k);
  }
  return base.isometry() * T;
}

void expect_same(const Pose& got, const Eigen::Isometry3d& want, double tol) {
  EXPECT_LE((got.position - want.translation()).norm(), tol);
  const Eigen::Matrix3d R = got.orientation.toRotationMatrix();
  EXPECT_LE((R - want.linear()).cwiseAbs().maxCoeff(), tol);
}

Eigen::MatrixXd random_q(const Robot& r, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd q(n, r.dof());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < r.dof(); ++j)
      q(i, j) = std::uniform_real_distribution<double>(std::max(r.lower_limits()(j), -2 * M_PI),
                                                       std::min(r.upper_limits()(j), 2 * M_PI))(rng);
  return q;
}

Pose off_origin_base() {
  Pose base;
  base.position = Eigen::Vector3d(0.3, -1.2, 0.5);
  base.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  return base;
}

TEST(RobotKdl, ForwardKinematicsMatchesKdlOnTheTipFrame) {
  Robot robot = gco::test::kr120();
  robot.set_base_pose(off_origin_base());
  const auto model = parse(kr120_path());
  const KDL::Chain chain = kdl_chain(*model, robot.base_link(), robot.tip_link());
  ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), robot.dof());
  const Eigen::MatrixXd q = random_q(robot, 1000, 1);
  const std::vector<Pose> batch = robot.forward_kinematics(q);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const Eigen::Isometry3d want = kdl_fk(chain, q.row(i).transpose(), robot.base_pose());
    expect_same(batch[static_cast<std::size_t>(i)], want, 1e-12);
    expect_same(robot.forward_kinematics(Eigen::VectorXd(q.row(i).transpose())), want, 1e-12);
  }
}

TEST(RobotKdl, LinkPosesMatchKdlForEveryCollisionLink) {
  Robot robot = gco::test::kr120();
  robot.set_base_pose(off_origin_base());
  const auto model = parse(kr120_path());
  const std::vector<std::string> links = robot.collision_links();
  ASSERT_GE(links.size(), 7u);
  std::vector<KDL::Chain> chains;
  for (const auto& l : links) chains.push_back(kdl_chain(*model, robot.base_link(), l));
  const Eigen::MatrixXd q = random_q(robot, 200, 2);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const Eigen::VectorXd qi = q.row(i).transpose();
    const std::vector<Pose> poses = robot.link_poses(qi);
    ASSERT_EQ(poses.size(), links.size());
    for (std::size_t k = 0; k < links.size(); ++k)
      expect_same(poses[k], kdl_fk(chains[k], qi, robot.base_pose()), 1e-12);
  }
}

/// A smooth reachable tool path: FK of a smooth joint curve (bent elbow, wrist off a4 ∥ a6).
std::vector<Pose> smooth_path(const Robot& robot, int n) {
  Eigen::MatrixXd q(n, robot.dof());
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    q.row(i) << 0.3 * std::sin(3 * s), -1.2 + 0.3 * s, 1.0 - 0.4 * s * s, 0.5 * std::cos(2 * s),
        1.2 - 0.3 * s, 0.8 * s;
  }
  return robot.forward_kinematics(q);
}

struct Outcome {
  Eigen::MatrixXd path_q;
  Eigen::VectorXd cold_q;  ///< a cold solve that needs random restarts
  bool operator==(const Outcome& o) const {
    // Bit for bit: == on doubles, not a tolerance.
    return path_q.rows() == o.path_q.rows() && (path_q.array() == o.path_q.array()).all() &&
           (cold_q.array() == o.cold_q.array()).all();
  }
};

Outcome solve_all(const Robot& robot, const std::vector<Pose>& path) {
  gco::IkOptions opt;
  opt.seed = 7;
  Outcome o;
  o.path_q = robot.inverse_kinematics_path(path, robot.nominal_configuration(), opt).q;
  Eigen::VectorXd far = robot.upper_limits().cwiseMin(3.0);  // seed far from the answer
  o.cold_q = robot.inverse_kinematics(path[path.size() / 2], far, opt).q;
  return o;
}

TEST(RobotDeterminism, FourThreadsFiveRoundsEqualTheSerialRunBitForBit) {
  const Robot shared = gco::test::kr120();
  const std::vector<Pose> path = smooth_path(shared, 300);
  const Outcome serial = solve_all(shared, path);
  ASSERT_GT(serial.path_q.rows(), 0);
  for (int round = 0; round < 5; ++round) {
    std::vector<Outcome> got(4);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        // Half the threads use the shared object, half their own copy (which shares the model).
        const Robot copy = shared;
        got[static_cast<std::size_t>(t)] = solve_all(t % 2 ? copy : shared, path);
      });
    }
    for (auto& th : threads) th.join();
    for (int t = 0; t < 4; ++t) EXPECT_TRUE(got[static_cast<std::size_t>(t)] == serial) << "round " << round << " thread " << t;
  }
}

TEST(RobotDeterminism, AResultDoesNotDependOnWhatRanBefore) {
  const Robot robot = gco::test::kr120();
  const std::vector<Pose> path = smooth_path(robot, 200);
  const Outcome first = solve_all(robot, path);
  // Other work on the same object and thread: other targets, position-only, another path.
  gco::IkOptions position_only;
  position_only.orientation_weight = 0.0;
  for (std::size_t k = 0; k < path.size(); k += 17) robot.inverse_kinematics(path[k], robot.lower_limits(), position_only);
  std::vector<Pose> reversed(path.rbegin(), path.rend());
  robot.inverse_kinematics_path(reversed, robot.upper_limits().cwiseMin(2.0));
  robot.link_poses(robot.nominal_configuration());
  EXPECT_TRUE(solve_all(robot, path) == first);
}

}  // namespace
