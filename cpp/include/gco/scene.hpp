#pragma once
/// The collision scene the planner validates with: static world boxes (grid tees, slab, ducts,
/// pipes), the carried component (the tile, held at the tool) and the robot's link shapes.
/// FCL 0.7 does the geometry; it stays behind the pimpl.
///
/// Contact tolerance. A tile seated on the flanges touches them, and a robot base stands on its
/// platform; touching is not a collision. Every body (tile and link shapes) is tested eroded by
/// `contact_tolerance()` (default 0.5 mm) on every face: a box shrinks by 2·tol per side, a
/// cylinder by tol in radius and 2·tol in length, a sphere by tol in radius (never below half
/// of the original size). So a contact is reported only when an obstacle reaches the eroded
/// body: a penetration deeper than the tolerance across a face (up to √2 × tolerance at an edge,
/// √3 × at a corner). `distance()` measures the real, uneroded shapes.
///
/// Continuous sweeps (what is checked between waypoints).
/// - Pose paths: the tool moves linearly in position and by slerp in orientation between
///   waypoints. A segment is cleared when the body, grown on every face by a bound M on how far
///   any of its points moves over the segment (|Δp| + ρ·Δθ, ρ the body's farthest point from
///   the tool origin), is collision free at the segment start: the swept volume lies inside
///   it. Otherwise the segment is bisected (midpoint checked) until M ≤ resolution(). This is a
///   conservative test: it finds every penetration deeper than tolerance + resolution.
/// - Joint paths: the joints move linearly between waypoints. The same bisection, with M taken
///   from forward kinematics at the sub-segment ends (× 1.1) and trusted only once no joint moves
///   more than 0.05 rad in the sub-segment (the chord-to-arc error is then < 0.02 %). This is
///   conservative sub-sampling, not a formal bound on the arm's motion.
/// - Joint paths skip what is proven clear (conservative advancement): a check (one body
///   against the obstacles, or one pair) found clear at a waypoint gets a lower bound c on its
///   distance there; while a bound on how far any point of the body can have moved since
///   (revolute joints: Σ_j path length of q_j × its distance from axis j, that distance grown
///   by the deeper joints' motion; for the carried component also its exact displacement at
///   each waypoint) stays below c, it cannot touch, at the waypoints or between them, and is
///   neither checked nor bisected. So every verdict is the one checking every waypoint gives;
///   waypoints where every check is proven clear cost no forward kinematics.
///
/// The robot itself (when set_robot was called, and robot_checks() is on, the default):
/// - the carried component against every link's shapes except those of the holding links (the
///   tool that holds it; by default the last collision link of the chain, which is the tool
///   when the URDF has one);
/// - self-collision between links that are not adjacent: links joined by one movable joint
///   (or rigidly) touch there by design and are skipped (Robot::collision_link_joints).
/// The same erosion applies: the first body eroded, the second real, so a contact is a
/// penetration deeper than the tolerance. Continuous sweeps grow the first body by both
/// bodies' motion bounds, which keeps the relative sweep conservative.
///
/// The tube check (check_cylinder) is the paper's validation of the generalized cylinder
/// itself: each slab between two consecutive sections, as the convex hull of their boundary
/// points, against the obstacles. It is a fast early warning that the demonstrated corridor is
/// blocked; the swept check of the tile and the robot stays the final word.

#include "gco/generalized_cylinder.hpp"
#include "gco/shapes.hpp"
#include "gco/types.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gco {

class Robot;

/// What a moving body met.
enum class CollisionKind {
  Obstacle,  ///< a static world box
  Robot,     ///< the carried component inside a robot link
  Self,      ///< a robot link inside another, non-adjacent link
};
/// "obstacle", "robot" or "self".
const char* to_string(CollisionKind kind);

/// What collided, and where along a path.
struct Collision {
  Eigen::Index waypoint = -1;  ///< the waypoint, or the start of the segment that collides
  double fraction = 0.0;       ///< 0 at the waypoint itself; in (0, 1) between waypoint and the next
  std::string body;            ///< the carried component's name ("tile" when unnamed) or a robot link
  /// OrientedBox::name of the obstacle, or the robot link that `body` is inside (kind != Obstacle)
  std::string obstacle;
  /// an obstacle, the robot, or the robot in itself
  CollisionKind kind = CollisionKind::Obstacle;
};

/// A slab of the generalized cylinder that meets an obstacle.
struct TubeCollision {
  Eigen::Index section = -1;  ///< the slab from section `section` to section + 1
  std::string obstacle;       ///< OrientedBox::name
};

/// The tube check of a generalized cylinder against the obstacles.
struct TubeReport {
  /// no slab meets an obstacle
  bool collision_free = true;
  std::vector<TubeCollision> collisions;  ///< every (slab, obstacle) that meets, by section
};

/// The result of checking a whole path.
struct SweepReport {
  /// nothing collides along the path
  bool collision_free = true;
  Collision first;  ///< the earliest collision along the path (waypoint −1 when collision free)
  /// Sorted waypoints i whose pose collides or (continuous sweeps) whose motion to i + 1 does.
  std::vector<Eigen::Index> colliding_waypoints;
  /// Smallest distance over the waypoints between any body and any obstacle (m, uneroded
  /// shapes, negative = penetration depth, as distance()); +inf with no obstacles, NaN when the
  /// sweep was asked not to measure it.
  double min_distance = 0.0;
};

/// Const queries may run concurrently (the Python bindings release the GIL on sweeps); do not
/// modify a scene while another thread queries it. Copies are deep (obstacles are rebuilt).
class Scene {
 public:
  Scene();
  ~Scene();
  /// A deep copy: the obstacles are rebuilt, the robot model is shared.
  Scene(const Scene& other);
  /// A deep copy: the obstacles are rebuilt, the robot model is shared.
  Scene& operator=(const Scene& other);
  /// Moves; the moved-from scene may only be assigned to or destroyed.
  Scene(Scene&&) noexcept;
  /// Moves; the moved-from scene may only be assigned to or destroyed.
  Scene& operator=(Scene&&) noexcept;

  /// Adds a static world box. Throws std::invalid_argument for an empty or duplicate name, a
  /// non-positive or non-finite size, a non-finite pose or a non-unit quaternion.
  void add_obstacle(const OrientedBox& box);
  /// Adds every box as add_obstacle does.
  void add_obstacles(const std::vector<OrientedBox>& boxes);
  /// The obstacles, in the order added.
  const std::vector<OrientedBox>& obstacles() const;

  /// The carried component (the tile) with its pose relative to the tool frame (the tip, tcp).
  void set_carried(const OrientedBox& component_in_tool_frame);
  /// The carried component in the tool frame (none before set_carried).
  const std::optional<OrientedBox>& carried() const;
  /// Nothing carried from now on.
  void clear_carried();

  /// Takes the robot's collision shapes (box, cylinder, sphere from the URDF) and keeps a copy of
  /// the robot for forward kinematics (copies share the model; the base pose is taken as is).
  /// The holding links become the default (the last collision link).
  void set_robot(const Robot& robot);
  /// Whether a robot is set (set_robot, and no clear_robot since).
  bool has_robot() const;
  /// Forgets the robot: its links are no longer checked.
  void clear_robot();

  /// Links whose shapes the carried component may touch (it is held by them). Throws
  /// std::invalid_argument for a name that is not among the robot's collision links, and
  /// std::runtime_error without a robot.
  void set_holding_links(const std::vector<std::string>& links);
  /// The links the carried component may touch (set_holding_links).
  const std::vector<std::string>& holding_links() const;
  /// On (the default): the carried component against the robot and robot self-collision are
  /// checked in check_configuration and sweep_joints. Off: obstacles only (the old pair set,
  /// kept for comparison in bench/worksite.py).
  void set_robot_checks(bool enabled);
  /// Whether the component against the robot and self-collision are checked (set_robot_checks).
  bool robot_checks() const;

  /// Contacts shallower than this are not collisions (m, default 5e-4). Throws for a negative or
  /// non-finite value.
  void set_contact_tolerance(double tolerance);
  /// Contacts shallower than this (m) are not collisions (set_contact_tolerance).
  double contact_tolerance() const;
  /// Smallest motion resolution (m): a continuous sweep bisects a segment until its motion
  /// bound is below the resolution, so the checks per segment grow as motion / resolution.
  static constexpr double kMinResolution = 1e-6;
  /// Motion resolution of continuous sweeps (m, default 1e-4). Throws std::invalid_argument
  /// unless finite and >= kMinResolution (1 µm).
  void set_resolution(double resolution);
  /// The motion resolution of continuous sweeps, m (set_resolution).
  double resolution() const;

  /// Single-pose checks report waypoint 0.
  /// The carried component at this tool pose (world frame). Throws std::runtime_error without a
  /// carried component, std::invalid_argument for a non-finite pose or non-unit quaternion.
  std::optional<Collision> check_pose(const Pose& tool_pose) const;
  /// The robot's links and the carried component (if any) at joint values q. Throws
  /// std::runtime_error without a robot, std::invalid_argument for a wrong size or NaN.
  std::optional<Collision> check_configuration(const Eigen::VectorXd& q) const;
  /// The carried component closer than `clearance` (m, real shapes) to a robot link other than
  /// the holding links at q, or a robot link inside another non-adjacent link (as in
  /// check_configuration). What a start needs: a tile grazing the arm is not a start a worker
  /// would hand over, and two contact models (FCL here, the physics engine that executes) part
  /// by a fraction of a millimetre on such a graze. Throws as check_configuration, and
  /// std::invalid_argument for a negative or non-finite clearance.
  std::optional<Collision> check_robot_clearance(const Eigen::VectorXd& q, double clearance) const;

  /// The carried component along a tool path; continuous also checks between waypoints.
  /// measure_distance = false skips SweepReport::min_distance (then NaN): the distance queries
  /// cost several times the collision checks (see bench/scene.py).
  SweepReport sweep_poses(const std::vector<Pose>& tool_path, bool continuous = true,
                          bool measure_distance = true) const;
  /// Robot links and carried component along a joint path (N × dof).
  SweepReport sweep_joints(const Eigen::MatrixXd& q_path, bool continuous = true,
                           bool measure_distance = true) const;

  /// The tube check: every slab between consecutive sections of `gc` (the convex hull of
  /// `boundary_samples` boundary points of each of its two sections) against the obstacles.
  /// Throws std::invalid_argument for boundary_samples outside [3, 16].
  TubeReport check_cylinder(const GeneralizedCylinder& gc, int boundary_samples = 12) const;

  /// Minimum distance between the carried component and the obstacles at this tool pose (m):
  /// > 0 clearance; 0 when just touching; < 0 when they overlap, minus the deepest penetration
  /// depth. +inf with no obstacles.
  double distance(const Pose& tool_pose) const;
  /// The same over the robot's links and the carried component at joint values q.
  double distance_configuration(const Eigen::VectorXd& q) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace gco
