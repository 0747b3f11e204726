#pragma once
/// The GCO planner: from aligned demonstrations, a start and a target to a validated joint path
/// (the paper's Figs. 9, 13, 14 and 16 in one call).

#include "gco/generalized_cylinder.hpp"
#include "gco/orientation.hpp"
#include "gco/robot.hpp"
#include "gco/scene.hpp"
#include "gco/types.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gco {

/// The planning method of the paper's experiments (Tables 1-3).
enum class Method {
  GC,    ///< positions from the cylinder, position-only IK (the paper's baseline)
  GCO,   ///< GC with the critical-orientation constraint
  GCT,   ///< GC with trajectory adaptation to a new start and target
  GCOT,  ///< GCO with trajectory adaptation
};
/// "GC", "GCO", "GCT" or "GCOT".
const char* to_string(Method method);

/// How the start relates to the (adapted) cylinder, as the paper's Fig. 15.
enum class StartCase {
  InsideCylinder,  ///< start on a section of the GC: reproduce from that section (Fig. 15a)
  Coplanar,        ///< outside, on the plane of section 0: connect, then follow the GC (Fig. 15b)
  Outside,         ///< outside and off that plane: lines to every demo start, re-encode (Fig. 15c)
};
/// "InsideCylinder", "Coplanar" or "Outside".
const char* to_string(StartCase start_case);

/// What a plan came to: the caller sends `joints` only when Ok.
enum class PlanStatus {
  Ok,         ///< every waypoint solved and the sweep is collision free
  IkFailed,   ///< some waypoint has no IK solution (see Plan::ik_status)
  Collision,  ///< the sweep through the scene hit something (see Plan::collision)
};
/// "Ok", "IkFailed" or "Collision".
const char* to_string(PlanStatus status);

/// Everything Planner::plan takes besides the demonstrations, the start and the target; each
/// default lives here once (the Python binding reads them).
struct PlannerOptions {
  /// GC, GCO, GCT or GCOT (the experiments' methods).
  Method method = Method::GCO;
  CriticalOptions critical;  ///< policy, k, installation plane, component half diagonal
  /// how the demonstrations are encoded (GeneralizedCylinder::encode)
  CylinderOptions cylinder;
  /// the inverse kinematics of every waypoint (full pose for GCO/GCOT, position for GC/GCT)
  IkOptions ik;
  /// Search the insertion point only before the axis first reaches the installation plane
  /// (critical.plane_*): the component must pass the opening there, while past it the demos
  /// converge on the seated target by construction and the area shrinks to nothing.
  bool insertion_before_plane = true;
  /// Start within this distance (m) of section 0's plane counts as coplanar with it.
  double coplanar_tolerance = 0.01;
  /// Spacing (m) of the straight connecting lines of the adaptation; 0 = the demos' mean spacing.
  double connection_spacing = 0.0;
  /// Human-in-the-loop refinement (Fig. 17): index of the corrective demonstration in the set,
  /// −1 for none. The first waypoint is then taken on the line from Γ to that demonstration at
  /// the shift ratio below, instead of at random (Outside) or at the start (other cases).
  int guide = -1;
  /// ρ of Eq. 10, read as the fraction of the way from Γ(s) to the corrective demonstration's
  /// sample D''(s): 0 is the axis, 1 the demonstration itself.
  double shift_ratio = 0.9;
  /// Our extension of Eq. 10 (the paper shifts the first waypoint only, and Eq. 3-5 then keep
  /// a fixed angle in the section frames, which drifts away from a demonstration that turns
  /// about Γ): every waypoint is Γ(s) + ρ (D''(s) − Γ(s)), and every critical orientation is
  /// moved ρ of the way (slerp) from the average toward D'''s orientation at its section. A
  /// correction that the other demonstrations would dilute (a flatter pass under a duct) then
  /// reaches the plan. Needs guide >= 0 to take effect.
  bool follow_guide = false;
  /// Goal anchoring, our extension of Eq. 3-5. The paper keeps the start's relative offset
  /// (η of Eq. 5) to the very end, so a plan ends η |g Γ| from the axis end, and the axis end is
  /// the demos' mean end: wherever imperfect demonstrations spread at the seat, the plan misses
  /// it, and with 1.5 mm between tile and web it hits one. The seat is known from the scene
  /// (the target pose given to plan(), a measured seat when the cell was measured). Over the
  /// final approach, w(s) = smoothstep((r(s) − anchor_hold) / anchor_length) of the remaining
  /// axis arc length r(s), each waypoint becomes q(s) = Γ(s) + w (p(s) − Γ(s)) + (1 − w)(seat −
  /// Γ(end)): η fades to 0 and the axis end slides onto the seat, so the plan ends on it exactly.
  /// Its offset from the seat across the plane normal is then scaled by w too, so the last
  /// anchor_hold metres follow the demos' mean final approach along the normal through the seat:
  /// a tile lowered between webs 1.5 mm away moves straight, and the mean of demos whose ends
  /// spread drifts sideways there. Oriented methods also
  /// slerp the orientation toward the seated one by 1 − w; of the seat_symmetry yaws about the
  /// plane normal that look the same (a square tile 4, a rectangular one 2), the one nearest the
  /// demos' mean final orientation is taken, so anchoring never forces a twist. When the path is
  /// shorter than anchor_length + anchor_hold both shrink in proportion. No anchored waypoint
  /// passes the seat along the plane normal (critical.plane_normal; the side the approach
  /// arrives from): noisy demos, each translated by its own noisy end, dip below it, and a tile
  /// below its seat is inside its supports. Applied to every method's positions (GC, GCT too)
  /// and to GCO/GCOT orientations. Adaptive critical orientations (Spread::Adaptive) are placed
  /// for the profile that ends on that seat, and none in the anchored rows (w < 1), whose
  /// orientation the anchoring sets whatever the keys say.
  bool anchor_goal = true;
  double anchor_length = 0.10;  ///< metres of axis over which η fades to 0 (> 0)
  double anchor_hold = 0.05;    ///< metres at the end already on the anchored path (>= 0)
  int seat_symmetry = 1;        ///< equivalent yaws of the seated component, in [1, kMaxSeatSymmetry]
  /// A start is physically possible only with the carried component at least this far (m)
  /// from the robot's links (Scene::check_robot_clearance; check_start). Finite, in [0, 0.1].
  double start_clearance = 2e-3;
  bool validate = true;     ///< tube check before IK, and the joint path swept through the scene
  bool continuous = true;   ///< also check between waypoints
  std::uint64_t seed = 0;   ///< first waypoint on section 1 in the Outside case; IK restarts

  /// Upper bound of seat_symmetry (each equivalent yaw is tried): one per degree.
  static constexpr int kMaxSeatSymmetry = 360;

  /// Throws std::invalid_argument naming the field and its range: every nested option
  /// (CriticalOptions, CylinderOptions, IkOptions) valid, coplanar_tolerance and
  /// connection_spacing finite and >= 0, guide >= -1, shift_ratio in [0, 1], anchor_length
  /// finite and > 0, anchor_hold finite and >= 0, seat_symmetry in [1, kMaxSeatSymmetry],
  /// start_clearance in [0, 0.1].
  void check() const;
};

/// Upper bound of the samples of one connecting line (its length / spacing): a spacing too
/// small for the distance to cover is rejected rather than planned for hours.
constexpr Eigen::Index kMaxConnectionSamples = 10000;

/// Milliseconds spent per stage; plan_ms() is the paper's computation time (encoding to IK).
/// validation_ms is the whole validation: the tube check (tube_ms, before IK) plus the sweep.
struct StageTimes {
  /// Milliseconds of each stage, wall clock.
  ///@{
  double encode_ms = 0, reproduce_ms = 0, orientation_ms = 0, ik_ms = 0, validation_ms = 0;
  double tube_ms = 0;
  ///@}
  /// The paper's computation time: encoding to IK, validation excluded.
  double plan_ms() const { return encode_ms + reproduce_ms + orientation_ms + ik_ms; }
  /// The time to a validated plan.
  double total_ms() const { return plan_ms() + validation_ms; }
};

/// A planned (and, when asked, validated) path: what Planner::plan returns, whatever its status.
struct Plan {
  /// Ok, IkFailed or Collision
  PlanStatus status = PlanStatus::Ok;
  /// the method it was planned with
  Method method = Method::GCO;
  /// how the start related to the cylinder (Fig. 15)
  StartCase start_case = StartCase::InsideCylinder;
  std::vector<Pose> poses;                ///< tcp waypoints, world frame
  Eigen::MatrixXd joints;                 ///< waypoints × dof
  std::vector<IkStatus> ik_status;        ///< per waypoint
  /// the first waypoint without an IK solution (−1: none)
  Eigen::Index first_ik_failure = -1;
  Eigen::Index insertion = -1;            ///< waypoint index of the insertion point ŝ (−1: none)
  std::vector<Eigen::Index> critical_indices;  ///< waypoint indices given a critical orientation
  double similarity_ratio = 0;            ///< η of the reproduction
  Eigen::Index first_section = 0;         ///< GC section of the first reproduced waypoint
  Eigen::Index connection = 0;            ///< waypoints of the connecting line before the GC part
  SweepReport collision;                  ///< validation result (collision_free when not run)
  /// The tube check of `cylinder` against the obstacles, run before IK when validating: an early
  /// word that the demonstrated corridor is blocked. Reported only; `collision` decides status.
  TubeReport tube;
  /// what each stage took
  StageTimes times;
  std::optional<GeneralizedCylinder> cylinder;  ///< the (adapted) GC the plan was sampled from
};

/// Where the robot stands at a start pose, and whether that is physically possible.
struct StartCheck {
  IkResult ik;  ///< the full-pose IK at the start, from the seed (as plan() seeds its path)
  /// The carried component closer than options.start_clearance to the robot, or the robot
  /// inside itself, at ik.q (kind Robot or Self); obstacles are left to the plan's validation.
  std::optional<Collision> robot_contact;
  /// The robot can stand there: IK converged and nothing touches it.
  bool possible() const { return ik.ok() && !robot_contact; }
};

/// Plans for one robot in one scene. Stateless between calls; const calls may run concurrently.
class Planner {
 public:
  /// The planner of `robot` in `scene` (both copied: the planner owns them).
  Planner(Robot robot, Scene scene);

  /// The robot it plans for.
  const Robot& robot() const { return robot_; }
  /// The scene it validates in.
  const Scene& scene() const { return scene_; }

  /// Plans from a start tool pose (world frame) to a target tool pose. GC and GCO use the
  /// demonstrations where they are (the target gives the final orientation); GCT and GCOT first
  /// translate them so each ends at the target and adapt to the start (StartCase). `seed_q` seeds
  /// the IK of the first waypoint (empty: the robot's nominal configuration). Throws
  /// std::invalid_argument on fewer than 3 or more than kMaxDemonstrations demos, invalid
  /// options (PlannerOptions::check), non-finite input or a wrong seed size.
  Plan plan(const AlignedSet& demonstrations, const Pose& start, const Pose& target,
            const PlannerOptions& options = {},
            const Eigen::VectorXd& seed_q = Eigen::VectorXd()) const;

  /// The configuration plan() starts from at `start` with these options (full-pose IK from the
  /// nominal configuration, or from `seed_q`), and its contacts with the robot itself. Start
  /// samplers use it to draw only physically possible starts.
  StartCheck check_start(const Pose& start, const PlannerOptions& options = {},
                         const Eigen::VectorXd& seed_q = Eigen::VectorXd()) const;

  /// As above from a joint configuration: the start pose is its forward kinematics and the
  /// first waypoint's IK is seeded from it.
  Plan plan_from_joints(const AlignedSet& demonstrations, const Eigen::VectorXd& start_q,
                        const Pose& target, const PlannerOptions& options = {}) const;

 private:
  Robot robot_;
  Scene scene_;
};

/// The paper's trajectory adaptation, step 1: every demonstration translated so that its last
/// position is `target` (orientations unchanged).
AlignedSet translate_to_target(const AlignedSet& demonstrations, const Eigen::Vector3d& target);

/// Step 2, Fig. 15c: a straight line from `start` to each demonstration's first sample,
/// prepended to it (the same number of line samples for all, so the set stays aligned).
/// Orientations slerp from `start`'s to each demonstration's first. Throws
/// std::invalid_argument for fewer than 3 or more than kMaxDemonstrations demonstrations, a
/// spacing that is not finite and > 0, or one that would need more than kMaxConnectionSamples
/// line samples.
AlignedSet connect_start(const AlignedSet& demonstrations, const Pose& start, double spacing);

}  // namespace gco
