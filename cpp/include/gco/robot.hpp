#pragma once
/// A serial robot arm read from a URDF: forward and inverse kinematics (KDL underneath), joint
/// limits, the collision primitives of its links, and time-parameterization of joint paths.
/// All poses are in the WORLD frame: world_T_tool = base_pose() * base_T_tool(q).

#include "gco/shapes.hpp"
#include "gco/types.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gco {

/// Outcome of one inverse-kinematics solve. Only `Converged` is a usable answer.
enum class IkStatus {
  Converged,      ///< within both tolerances (position only when orientation_weight == 0), within limits
  MaxIterations,  ///< iterations and restarts used up without reaching the tolerances
  JointLimits,    ///< not converged, and the best attempt is pinned against a joint limit
  Unreachable,    ///< the target is farther from the first joint than the arm can stretch
  Discontinuity,  ///< path mode: converged, but some joint moved more than max_joint_step (a flip)
  SolverError,    ///< KDL's FK or Jacobian solver returned an error code
};

/// Name of a status, e.g. "Converged".
const char* to_string(IkStatus status);

/// Options of the damped-least-squares (Levenberg–Marquardt) solver.
struct IkOptions {
  double position_tolerance = 1e-7;     ///< m, |p_target − p(q)|
  double orientation_tolerance = 1e-6;  ///< rad, angle of R_target R(q)ᵀ
  int max_iterations = 200;             ///< per attempt (the warm start and each restart)
  int restarts = 20;                    ///< random restarts, uniform within limits, after the warm start fails
  /// Weight of the orientation rows against the position rows (rad counted as m). 0 means
  /// position-only: orientation free, as the paper's GC baseline; convergence then ignores it.
  double orientation_weight = 1.0;
  double max_joint_step = 0.35;         ///< rad, path mode: larger joint steps between waypoints are flips
  std::uint64_t seed = 0;               ///< seeds the restarts (std::mt19937_64): results are reproducible

  static constexpr int kMaxIterations = 100000;  ///< upper bound of max_iterations
  static constexpr int kMaxRestarts = 10000;     ///< upper bound of restarts
  /// Throws std::invalid_argument naming the field and its range: tolerances and
  /// max_joint_step finite and > 0, orientation_weight finite and >= 0, max_iterations in
  /// [1, kMaxIterations], restarts in [0, kMaxRestarts].
  void check() const;
};

/// One solve: the best joint vector found (always within limits), its status and residuals.
struct IkResult {
  Eigen::VectorXd q;                       ///< dof joint values, within limits
  /// Converged, or why not
  IkStatus status = IkStatus::MaxIterations;
  double position_error = 0.0;             ///< m
  double orientation_error = 0.0;          ///< rad (reported even in position-only mode)
  int iterations = 0;                      ///< over all attempts
  /// The solve converged (q reaches the target within the tolerances).
  bool ok() const { return status == IkStatus::Converged; }
};

/// A path solve: waypoint i is seeded from the solution of waypoint i − 1.
struct PathIkResult {
  Eigen::MatrixXd q;                    ///< N × dof, one row per waypoint
  std::vector<IkStatus> status;         ///< per waypoint
  Eigen::VectorXd position_error;       ///< per waypoint, m
  Eigen::VectorXd orientation_error;    ///< per waypoint, rad
  Eigen::Index first_failure = -1;      ///< first waypoint whose status is not Converged, −1 if none
  double max_joint_step = 0.0;          ///< largest |Δq_j| between consecutive waypoints, rad
  /// Every waypoint converged.
  bool ok() const { return first_failure < 0; }
};

/// A serial chain from `base_link` to `tip_link` of a URDF. Copies share the immutable model
/// (cheap, thread-safe); the base pose is per copy. Const calls may run concurrently.
class Robot {
 public:
  /// Throws std::invalid_argument for a missing file, a malformed URDF, an unknown link, a tip
  /// that does not descend from the base, an unsupported joint type, or a chain without
  /// movable joints. urdfdom's own messages (console_bridge's log, printed on stderr by
  /// default) are taken while it parses and put on the exception's one line instead; a URDF
  /// that loads has its warnings logged as before. Parses are serialised (the log is global).
  static Robot from_urdf_file(const std::string& path, const std::string& base_link = "base_link",
                              const std::string& tip_link = "tcp");
  /// The same, from the URDF's text.
  static Robot from_urdf_string(const std::string& xml, const std::string& base_link = "base_link",
                                const std::string& tip_link = "tcp");

  /// Number of movable joints of the chain.
  int dof() const;
  std::string name() const;                 ///< the URDF robot name
  /// The chain's root link (the URDF name).
  std::string base_link() const;
  /// The chain's tip link, the frame FK and IK work in (tcp).
  std::string tip_link() const;
  std::vector<std::string> joint_names() const;  ///< movable joints, base to tip
  Eigen::VectorXd lower_limits() const;     ///< rad (m for prismatic); −inf for continuous joints
  /// rad (m for prismatic); +inf for continuous joints
  Eigen::VectorXd upper_limits() const;
  Eigen::VectorXd velocity_limits() const;  ///< rad/s from the URDF; +inf when absent
  /// The default IK seed: the middle of each joint's limits (a finite limit if only one is,
  /// 0 for continuous joints); the same rule for any URDF. For the KUKA arms this is the arm
  /// raised forward with a straight wrist; that wrist is singular (a4 ∥ a6), which the damped
  /// solver handles (the 10,000-pose round trip test starts from it).
  Eigen::VectorXd nominal_configuration() const;
  /// Largest distance from the first movable joint's origin the tip can reach (inf with
  /// prismatic joints): targets beyond it are reported Unreachable without restarts.
  double reach() const;

  /// The base link's pose in the world (identity unless set).
  Pose base_pose() const;
  void set_base_pose(const Pose& world_T_base);  ///< throws on non-finite values / non-unit quaternion

  /// Tool (tip link) pose in the world. Throws std::invalid_argument on wrong size or NaN;
  /// q outside the limits is computed as given (FK is geometry).
  Pose forward_kinematics(const Eigen::VectorXd& q) const;
  /// One pose per row of q (N × dof).
  std::vector<Pose> forward_kinematics(const Eigen::MatrixXd& q) const;

  /// The geometric Jacobian of the tip at q in the world frame (6 × dof): rows 0-2 the tip
  /// point's linear velocity (m/s), rows 3-5 the angular velocity (rad/s), per unit joint rate.
  /// Same exceptions as forward_kinematics.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& q) const;
  /// Yoshikawa's manipulability sqrt(det(J Jᵀ)) of jacobian(q) with its linear rows divided by
  /// `length` (m): with a length of the arm's size (e.g. reach()) the measure has no unit, so
  /// one threshold serves arms of any size. 0 at a singularity (and always with fewer than 6
  /// joints). Throws std::invalid_argument for a length that is not finite and > 0.
  double manipulability(const Eigen::VectorXd& q, double length = 1.0) const;

  /// Solves for the tip pose `target` (world frame) from `seed` (clamped into the limits).
  /// Never returns a silent wrong answer: anything but Converged says why.
  IkResult inverse_kinematics(const Pose& target, const Eigen::VectorXd& seed,
                              const IkOptions& options = {}) const;
  /// Solves every waypoint, each seeded from the previous solution (the first from `seed`).
  /// A converged waypoint whose joints moved more than options.max_joint_step from the
  /// previous waypoint is reported Discontinuity (the first waypoint is not compared to seed).
  PathIkResult inverse_kinematics_path(const std::vector<Pose>& waypoints,
                                       const Eigen::VectorXd& seed,
                                       const IkOptions& options = {}) const;

  /// Every box/cylinder/sphere collision primitive of the chain's links and of the links
  /// fixed to them outside the chain (e.g. a tool when tip_link is the flange). Mesh
  /// geometry is not supported and skipped.
  std::vector<LinkShape> collision_shapes() const;
  /// The distinct link names of collision_shapes(), in order (base to tip).
  std::vector<std::string> collision_links() const;
  /// World pose of each collision_links() entry at q.
  std::vector<Pose> link_poses(const Eigen::VectorXd& q) const;
  /// link_poses(q), and the tool pose forward_kinematics(q) gives, from one pass of the chain.
  /// With `joint_axes`, also each movable joint's axis in the world (6 × dof: a point on it,
  /// its unit direction).
  std::vector<Pose> link_poses(const Eigen::VectorXd& q, Pose& tool_pose,
                               Eigen::Matrix<double, 6, Eigen::Dynamic>* joint_axes = nullptr) const;
  /// For each collision_links() entry, how many movable joints lie between base_link and it.
  /// Links whose counts differ by at most one are joined by one joint (or rigidly) and touch
  /// there by design: self-collision checks skip such pairs.
  std::vector<int> collision_link_joints() const;

  struct Model;  ///< KDL chain + urdfdom facts, private to robot.cpp

 private:
  explicit Robot(std::shared_ptr<const Model> model);
  std::shared_ptr<const Model> model_;
  Pose base_;
};

/// The pose of link `to` in the frame of link `from` when every joint between them in the URDF's
/// tree is fixed (tool0 → tcp, flange → tcp): what converts a pose recorded in one frame of the
/// tool into another. Throws std::invalid_argument for a missing or malformed URDF, an unknown
/// link, or a chain that passes a movable joint (the message names it and its links).
Pose fixed_transform_from_urdf_file(const std::string& path, const std::string& from,
                                    const std::string& to);
/// The same, from the URDF's text.
Pose fixed_transform_from_urdf_string(const std::string& xml, const std::string& from,
                                      const std::string& to);

/// Time-parameterization for execution: a time per waypoint (t₀ = 0, non-decreasing) such that
/// no joint exceeds its velocity limit on any segment (constant velocity between waypoints) and
/// the velocity change at every waypoint, starting and ending at rest, stays within the
/// acceleration limit. velocity_scale in (0, 1] slows the whole motion uniformly in time
/// (velocities × s, accelerations × s²). Throws std::invalid_argument on bad sizes (waypoints,
/// the rows of q, outside [1, kMaxWaypoints]; no joint column; limits of another length), NaN or
/// non-positive limits, times that overflow, and a segment moving more than 1e-9 rad whose
/// duration is lost below the resolution of the times before it (a path too long for doubles).
Eigen::VectorXd time_parameterize(const Eigen::MatrixXd& q, const Eigen::VectorXd& velocity_limits,
                                  const Eigen::VectorXd& acceleration_limits,
                                  double velocity_scale = 1.0);

/// A timed joint trajectory: what a controller is sent (a ROS JointTrajectory, a KRL program).
struct Trajectory {
  Eigen::VectorXd time;           ///< s from the start, t₀ = 0, non-decreasing (N)
  Eigen::MatrixXd positions;      ///< rad (m for prismatic), N × dof
  Eigen::MatrixXd velocities;     ///< rad/s at each waypoint, zero at both ends
  Eigen::MatrixXd accelerations;  ///< rad/s² at each waypoint
};

/// time_parameterize, with the velocity and acceleration at every waypoint from the same
/// timing: the velocity is the time-weighted mean of the two neighbouring segments' constant
/// velocities (second-order accurate on uneven steps), the acceleration their difference over
/// the half segments around the waypoint, exactly the quantity time_parameterize keeps within
/// the acceleration limit. So |velocities| <= velocity_limits and |accelerations| <=
/// acceleration_limits (each × velocity_scale, × velocity_scale²). Same exceptions.
Trajectory timed_trajectory(const Eigen::MatrixXd& q, const Eigen::VectorXd& velocity_limits,
                            const Eigen::VectorXd& acceleration_limits,
                            double velocity_scale = 1.0);

/// Where a recorded trajectory (a plan file's, part by part) departs from timed_trajectory's
/// rule or from its limits: what a reader checks before anything is sent.
struct RateCheck {
  /// What departs (Ok: nothing).
  enum class Kind {
    Ok,                 ///< the rates are those of the rule, within the limits
    SegmentVelocity,    ///< a segment moves faster than its limit (got, want = the limit)
    Velocity,           ///< a recorded velocity is not the rule's (got, want)
    Acceleration,       ///< a recorded acceleration is not the rule's (got, want)
    VelocityLimit,      ///< a recorded velocity over its limit (got, want = the limit)
    AccelerationLimit,  ///< a recorded acceleration over its limit (got, want = the limit)
  };
  /// what departs
  Kind kind = Kind::Ok;
  Eigen::Index sample = -1;  ///< the waypoint (the segment's first for SegmentVelocity)
  /// the joint (column) that departs
  Eigen::Index joint = -1;
  /// The recorded value and the rule's (or the limit), rad/s or rad/s².
  ///@{
  double got = 0.0, want = 0.0;
  ///@}
};
/// The first departure, in that order of kinds, of velocities and accelerations (N × dof) from
/// what `time` (strictly increasing) and `positions` give by timed_trajectory's rule (at rest at
/// both ends, the time-weighted mean of the neighbouring segments' velocities, their change over
/// the half segments) by more than `tolerance` × the limit, or past the limits × (1 + tolerance).
/// Throws std::invalid_argument for mismatched sizes, fewer than 2 samples or time that does not
/// strictly increase.
RateCheck check_rates(const Eigen::VectorXd& time, const Eigen::MatrixXd& positions,
                      const Eigen::MatrixXd& velocities, const Eigen::MatrixXd& accelerations,
                      const Eigen::VectorXd& velocity_limits,
                      const Eigen::VectorXd& acceleration_limits, double tolerance);

}  // namespace gco
