#pragma once
/// Transfer motions: collision-free joint paths between two configurations that no
/// demonstration covers (the feed to the learnt skill's start; after the release, the retract
/// to the feed). OMPL plans them (RRT-Connect in the robot's joint box) with a Scene as its
/// validity checker, OMPL's own simplifier shortens and smooths the path, and then the scene's
/// continuous joint sweep (the check the skill passes) proves the interpolated result. OMPL
/// stays behind this header.
///
/// Reproducible from `seed`: the state sampler and the simplifier draw from generators seeded
/// by it, planning stops at the first path (the time limit is a bound, not a budget), and the
/// simplifier runs a fixed amount of work (simplifyMax). OMPL's console output is silenced
/// (ompl::msg log level LOG_NONE, a process-wide setting of OMPL's) on the first call.
///
/// What is not guaranteed: optimality (RRT-Connect finds a path, the simplifier shortens it), and
/// completeness within `max_planning_time`.

#include "gco/scene.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace gco {

class Robot;

/// Options of plan_transfer. Angles in rad, times in s.
struct TransferOptions {
  double max_planning_time = 5.0;    ///< bound on RRT-Connect's search, (0, 600]
  /// Longest joint-space step (Euclidean, rad) OMPL's motion checker takes between checked
  /// states while planning and simplifying, (0, 1]. The final sweep is continuous whatever it is.
  double check_resolution = 0.05;
  double range = 0.0;                ///< RRT-Connect's extension step (rad); 0: OMPL's default
  /// The returned path is interpolated so that no joint moves more than this between two
  /// waypoints (what the timing and the controller see), (0, 1].
  double waypoint_spacing = 0.05;
  std::uint64_t seed = 0;            ///< seeds the sampler and the simplifier
  /// Plans tried when the final sweep finds a contact between OMPL's checked states: each
  /// retry halves check_resolution and takes the next seed, [1, 16].
  int attempts = 3;

  /// Throws std::invalid_argument naming the field and its range.
  void check() const;
};

/// What a transfer came to.
enum class TransferStatus {
  Ok,                ///< path found, simplified and proven by the continuous sweep
  StartInCollision,  ///< `from` is not a valid configuration of the scene
  GoalInCollision,   ///< `to` is not
  NoPath,            ///< no path within max_planning_time
  SweepCollision,    ///< every attempt's path met something between OMPL's checked states
};
/// "Ok", "StartInCollision", ...
const char* to_string(TransferStatus status);

/// A planned transfer.
struct TransferResult {
  /// Ok, or why there is no path
  TransferStatus status = TransferStatus::NoPath;
  Eigen::MatrixXd path;        ///< N × dof joint path from `from` to `to` (empty unless Ok)
  double planning_ms = 0.0;    ///< RRT-Connect, all attempts
  double simplify_ms = 0.0;    ///< OMPL's simplifier, all attempts
  double validation_ms = 0.0;  ///< the continuous sweeps of the interpolated paths
  int attempts = 0;            ///< plans made
  int planned_states = 0;      ///< states of the last plan before simplification
  int simplified_states = 0;   ///< after
  Collision collision;         ///< what the start, goal or last sweep met (status != Ok)
  SweepReport sweep;           ///< the final sweep (of the returned path when Ok)
};

/// Plans a transfer from joint vector `from` to `to` for `robot` in `scene` (which must hold the
/// same robot, set_robot; a carried component in the scene is carried along). Joint bounds are
/// the robot's limits (a continuous joint is bounded to ±2π). Throws std::invalid_argument for
/// sizes that are not the robot's dof, non-finite values, configurations outside the limits or
/// bad options; std::runtime_error for a scene without a robot.
TransferResult plan_transfer(const Scene& scene, const Robot& robot, const Eigen::VectorXd& from,
                             const Eigen::VectorXd& to, const TransferOptions& options = {});

}  // namespace gco
