#include "gco/scene.hpp"

#include "gco/robot.hpp"
#include "gco/volume.hpp"

#include "bounds.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>

namespace gco {

const char* to_string(CollisionKind kind) {
  switch (kind) {
    case CollisionKind::Obstacle: return "obstacle";
    case CollisionKind::Robot: return "robot";
    case CollisionKind::Self: return "self";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kJointTrust = 0.05;   // rad: joint sub-segments shorter than this use the chord bound
constexpr double kJointMargin = 1.1;   // chord-to-arc safety factor on joint sub-segments
constexpr int kMaxDepth = 64;
constexpr double kExactBelow = 0.05;
constexpr Eigen::Index kRenew = 16;   // waypoints: proofs ending this soon are renewed early  // m: clearances below this are measured by FCL's distance          // bisection depth cap (2⁻⁶⁴ of a segment)

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

/// One moving collision primitive: the carried component or a robot link shape.
struct Body {
  std::string name;
  int frame = -1;                    ///< −1: tool frame; k ≥ 0: k-th entry of Robot::link_poses
  double real_radius = 0.0;          ///< farthest point of the real primitive from its centre
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  ///< primitive in its frame
  LinkShape::Kind kind = LinkShape::Kind::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< real: box sides / (r, l, 0) / (r, 0, 0)
  Eigen::Vector3d eroded = Eigen::Vector3d::Zero();  ///< the same, eroded by the contact tolerance
  double radius = 0.0;   ///< farthest point of the eroded primitive from its own centre
  double reach = 0.0;    ///< farthest point of the eroded primitive from its frame's origin
  double real_reach = 0.0;  ///< the same for the real primitive
  int joints = 0;        ///< movable joints that move it (the first `joints` of the chain)
  Geometry real_geometry, eroded_geometry;
};

Geometry make_geometry(LinkShape::Kind kind, const Eigen::Vector3d& dims, double grow) {
  switch (kind) {
    case LinkShape::Kind::Box:
      return std::make_shared<fcl::Boxd>(dims.x() + 2 * grow, dims.y() + 2 * grow,
                                         dims.z() + 2 * grow);
    case LinkShape::Kind::Cylinder:
      return std::make_shared<fcl::Cylinderd>(dims.x() + grow, dims.y() + 2 * grow);
    case LinkShape::Kind::Sphere:
      return std::make_shared<fcl::Sphered>(dims.x() + grow);
  }
  throw std::logic_error("unknown shape kind");
}

/// Erodes by `tol` on every face, never below half the original size.
Eigen::Vector3d erode(LinkShape::Kind kind, const Eigen::Vector3d& size, double tol) {
  Eigen::Vector3d e = size;
  auto side = [&](double s) { return std::max(s - 2 * tol, s / 2); };
  auto radius = [&](double r) { return std::max(r - tol, r / 2); };
  switch (kind) {
    case LinkShape::Kind::Box:
      e = Eigen::Vector3d(side(size.x()), side(size.y()), side(size.z()));
      break;
    case LinkShape::Kind::Cylinder:
      e = Eigen::Vector3d(radius(size.x()), side(size.y()), 0.0);
      break;
    case LinkShape::Kind::Sphere:
      e = Eigen::Vector3d(radius(size.x()), 0.0, 0.0);
      break;
  }
  return e;
}

double bounding_radius(LinkShape::Kind kind, const Eigen::Vector3d& dims) {
  switch (kind) {
    case LinkShape::Kind::Box:
      return dims.norm() / 2;
    case LinkShape::Kind::Cylinder:
      return std::hypot(dims.x(), dims.y() / 2);
    case LinkShape::Kind::Sphere:
      return dims.x();
  }
  return 0.0;
}

/// Farthest point of a primitive of these dimensions from the origin of the frame it is
/// placed in by `offset`.
double reach_of(const Body& b, const Eigen::Vector3d& dims) {
  if (b.kind != LinkShape::Kind::Box) return b.offset.translation().norm() + bounding_radius(b.kind, dims);
  double reach = 0.0;  // tighter for a box: the farthest corner
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1 ? 0.5 : -0.5) * dims.x(), (c & 2 ? 0.5 : -0.5) * dims.y(),
                                 (c & 4 ? 0.5 : -0.5) * dims.z());
    reach = std::max(reach, (b.offset * corner).norm());
  }
  return reach;
}

void finish_body(Body& b, double tol) {
  b.eroded = erode(b.kind, b.size, tol);
  b.radius = bounding_radius(b.kind, b.eroded);
  b.reach = reach_of(b, b.eroded);
  b.real_reach = reach_of(b, b.size);
  b.real_radius = bounding_radius(b.kind, b.size);
  b.real_geometry = make_geometry(b.kind, b.size, 0.0);
  b.eroded_geometry = make_geometry(b.kind, b.eroded, 0.0);
}

/// Two moving bodies checked against each other: `first` eroded (and grown in sweeps), `second`
/// real.
struct Pair {
  int first = -1;
  int second = -1;
  CollisionKind kind = CollisionKind::Robot;
};

void validate_pose(const Pose& pose, const std::string& what) {
  if (!pose.position.allFinite()) throw std::invalid_argument(what + ": position is not finite");
  const double norm = pose.orientation.coeffs().norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-5) {
    throw std::invalid_argument(what + ": orientation must be a unit quaternion, norm is " +
                                std::to_string(norm));
  }
}

Eigen::Isometry3d to_isometry(const Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.orientation.normalized().toRotationMatrix();
  T.translation() = p.position;
  return T;
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

/// Obstacles carry their index + 1 as user data; moving probes carry none.
int obstacle_of(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b) {
  void* data = a->getUserData() ? a->getUserData() : b->getUserData();
  return static_cast<int>(reinterpret_cast<std::intptr_t>(data)) - 1;
}

struct CollideData {
  int obstacle = -1;
};

bool collide_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
  auto* data = static_cast<CollideData*>(raw);
  if (data->obstacle >= 0) return true;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  if (result.isCollision()) {
    data->obstacle = obstacle_of(a, b);
    return true;
  }
  return false;
}

struct PenetrationData {
  double depth = -1.0;  ///< deepest penetration; −1 when nothing touches
};

bool penetration_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
  auto* data = static_cast<PenetrationData*>(raw);
  fcl::CollisionRequestd request(8, true);
  fcl::CollisionResultd result;
  fcl::collide(a, b, request, result);
  for (std::size_t i = 0; i < result.numContacts(); ++i) {
    data->depth = std::max(data->depth, std::max(result.getContact(i).penetration_depth, 0.0));
  }
  if (result.isCollision()) data->depth = std::max(data->depth, 0.0);
  return false;  // visit every overlapping obstacle: we want the deepest
}

struct DistanceData {
  double min = kInf;
};

bool distance_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw,
                       double& dist) {
  auto* data = static_cast<DistanceData*>(raw);
  dist = data->min;  // lets the tree prune everything farther than what we already have
  if (a->getAABB().distance(b->getAABB()) >= data->min) return false;
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(a, b, request, result);
  data->min = std::min(data->min, std::max(result.min_distance, 0.0));
  dist = data->min;
  return data->min <= 0.0;
}

struct Hit {
  int body = -1;
  int obstacle = -1;  ///< obstacle index, or the other body's index when kind != Obstacle
  CollisionKind kind = CollisionKind::Obstacle;
};

/// An obstacle box for the cheap distance bounds: centre, axes, half sides.
struct Slab {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;  ///< columns: the box axes in the world
  Eigen::Vector3d half;
};

/// Distance from a point to a box (0 inside).
double point_distance(const Slab& box, const Eigen::Vector3d& x) {
  const Eigen::Vector3d local = box.axes.transpose() * (x - box.centre);
  return (local.cwiseAbs() - box.half).cwiseMax(0.0).norm();
}

/// Separating-axis test of two oriented boxes (15 axes): true when they are disjoint.
bool separated(const Eigen::Isometry3d& a, const Eigen::Vector3d& ha, const Eigen::Isometry3d& b,
               const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d Ra = a.linear(), Rb = b.linear();
  const Eigen::Matrix3d C = Ra.transpose() * Rb;
  const Eigen::Matrix3d A = C.cwiseAbs().array() + 1e-12;
  const Eigen::Vector3d t = Ra.transpose() * (b.translation() - a.translation());
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t(i)) > ha(i) + A.row(i).dot(hb)) return true;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(C.col(j))) > ha.dot(A.col(j)) + hb(j)) return true;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha(i1) * A(i2, j) + ha(i2) * A(i1, j);
      const double rb = hb(j1) * A(i, j2) + hb(j2) * A(i, j1);
      if (std::abs(t(i2) * C(i1, j) - t(i1) * C(i2, j)) > ra + rb) return true;
    }
  }
  return false;
}

/// True when an axis of `box` or of the world separates every point of `a` and `b` from it by
/// more than 1e-9 m (far beyond rounding, so GJK would find them apart too).
bool vertices_separated(const Slab& box, const std::vector<Eigen::Vector3d>& a,
                        const std::vector<Eigen::Vector3d>& b) {
  constexpr double kGap = 1e-9;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;  // in the box's frame
  Eigen::Vector3d wlo = lo, whi = hi;                               // in the world
  for (const auto* points : {&a, &b}) {
    for (const Eigen::Vector3d& v : *points) {
      const Eigen::Vector3d d = v - box.centre;
      const Eigen::Vector3d local = box.axes.transpose() * d;
      lo = lo.cwiseMin(local);
      hi = hi.cwiseMax(local);
      wlo = wlo.cwiseMin(d);
      whi = whi.cwiseMax(d);
    }
  }
  const Eigen::Vector3d world_half = box.axes.cwiseAbs() * box.half;
  for (int i = 0; i < 3; ++i) {
    if (lo(i) > box.half(i) + kGap || hi(i) < -box.half(i) - kGap) return true;
    if (wlo(i) > world_half(i) + kGap || whi(i) < -world_half(i) - kGap) return true;
  }
  return false;
}

/// Half sides of the box enclosing a primitive of these dimensions (box sides / (r, l) / (r)).
Eigen::Vector3d enclosing_half(LinkShape::Kind kind, const Eigen::Vector3d& dims) {
  switch (kind) {
    case LinkShape::Kind::Box: return dims / 2;
    case LinkShape::Kind::Cylinder: return Eigen::Vector3d(dims.x(), dims.x(), dims.y() / 2);
    case LinkShape::Kind::Sphere: return Eigen::Vector3d::Constant(dims.x());
  }
  return Eigen::Vector3d::Zero();
}

/// Largest gap along a face normal of either box between two oriented boxes (`a` and `b` give
/// centre and axes, ha / hb the half sides): a lower bound on their distance, ≤ 0 when no face
/// normal separates them.
double face_gap(const Eigen::Isometry3d& a, const Eigen::Vector3d& ha, const Eigen::Matrix3d& Rb,
                const Eigen::Vector3d& cb, const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d C = a.linear().transpose() * Rb;
  const Eigen::Matrix3d A = C.cwiseAbs();
  const Eigen::Vector3d t = a.linear().transpose() * (cb - a.translation());
  double gap = -kInf;
  for (int i = 0; i < 3; ++i) gap = std::max(gap, std::abs(t(i)) - ha(i) - A.row(i).dot(hb));
  for (int j = 0; j < 3; ++j) gap = std::max(gap, std::abs(t.dot(C.col(j))) - ha.dot(A.col(j)) - hb(j));
  return gap;
}

/// Per-sweep memory of how far each body's centre may move before it can reach an obstacle:
/// the obstacle-free ball around `anchor` has radius `free` (conservative advancement with
/// bounding spheres). Local to one call, so no state outlives a query.
struct Clearance {
  std::vector<Eigen::Vector3d> anchor;
  std::vector<double> free;  ///< < 0: not measured yet
};

struct CandidateData {
  std::vector<int> obstacles;
};

bool candidate_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
  const int o = obstacle_of(a, b);
  if (o >= 0) static_cast<CandidateData*>(raw)->obstacles.push_back(o);
  return false;  // the broadphase pairs are all we want: keep going
}

}  // namespace

struct Scene::Impl {
  std::vector<OrientedBox> boxes;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::unordered_set<std::string> names;
  std::optional<OrientedBox> carried;
  std::vector<LinkShape> link_shapes;
  std::vector<std::string> link_names;
  std::vector<int> link_joints;  ///< movable joints from the base, per link_names entry
  std::vector<std::string> holding;
  bool robot_checks = true;
  std::optional<Robot> robot;
  double tolerance = 5e-4;
  double resolution = 1e-4;
  // Derived from the above by rebuild_bodies(): carried first (if any), then link shapes.
  std::vector<Body> bodies;
  int carried_body = -1;
  std::vector<Pair> pairs;  ///< body-body checks: carried vs robot, then self-collision
  std::vector<Slab> slabs;  ///< the obstacles again, for the cheap bounds
  /// Conservative advancement along joint paths, per check (bodies against the obstacles,
  /// then pairs): the joints [first, last) that move its moving body (for a pair, the deeper
  /// body relative to the other) and that body. Empty without a robot or with a prismatic
  /// joint (then every waypoint is checked).
  struct Advance {
    int first = 0, last = 0, body = -1;
  };
  std::vector<Advance> advance;

  void add(const OrientedBox& box) {
    if (box.name.empty()) throw std::invalid_argument("Scene.add_obstacle: the box needs a name");
    validate_box(box, "Scene.add_obstacle: obstacle");
    if (names.count(box.name)) {
      throw std::invalid_argument("Scene.add_obstacle: duplicate obstacle name '" + box.name + "'");
    }
    names.insert(box.name);
    boxes.push_back(box);
    slabs.push_back({box.pose.position, box.pose.orientation.normalized().toRotationMatrix(),
                     box.size / 2});
    auto geometry = std::make_shared<fcl::Boxd>(box.size.x(), box.size.y(), box.size.z());
    auto object = std::make_unique<fcl::CollisionObjectd>(geometry, to_isometry(box.pose));
    object->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(boxes.size())));
    object->computeAABB();
    manager.registerObject(object.get());
    objects.push_back(std::move(object));
  }

  void rebuild_bodies() {
    bodies.clear();
    carried_body = -1;
    if (carried) {
      Body b;
      b.name = carried->name.empty() ? "tile" : carried->name;
      b.frame = -1;
      b.offset = to_isometry(carried->pose);
      b.kind = LinkShape::Kind::Box;
      b.size = carried->size;
      finish_body(b, tolerance);
      carried_body = 0;
      bodies.push_back(std::move(b));
    }
    for (const LinkShape& s : link_shapes) {
      Body b;
      b.name = s.link;
      const auto it = std::find(link_names.begin(), link_names.end(), s.link);
      b.frame = static_cast<int>(it - link_names.begin());
      b.offset = to_isometry(s.origin);
      b.kind = s.kind;
      b.size = s.size;
      finish_body(b, tolerance);
      bodies.push_back(std::move(b));
    }
    pairs.clear();
    advance.clear();
    if (robot) {
      for (Body& b : bodies) {
        b.joints = b.frame < 0 ? static_cast<int>(robot->dof())
                               : link_joints[static_cast<std::size_t>(b.frame)];
      }
    }
    if (robot_checks) make_pairs();
    if (robot) make_advance();
  }

  void make_advance() {
    if (!std::isfinite(robot->reach())) return;  // a prismatic joint
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      advance.push_back({0, bodies[i].joints, static_cast<int>(i)});
    }
    // A joint that moves both bodies of a pair moves them rigidly together; only the joints
    // between them move one relative to the other (the chain is serial).
    for (const Pair& p : pairs) {
      const Body& a = bodies[static_cast<std::size_t>(p.first)];
      const Body& b = bodies[static_cast<std::size_t>(p.second)];
      advance.push_back({std::min(a.joints, b.joints), std::max(a.joints, b.joints),
                         a.joints > b.joints ? p.first : p.second});
    }
  }

  void make_pairs() {
    for (std::size_t j = 0; j < bodies.size(); ++j) {
      const Body& link = bodies[j];
      if (link.frame < 0 || carried_body < 0) continue;
      if (std::find(holding.begin(), holding.end(), link.name) != holding.end()) continue;
      pairs.push_back({carried_body, static_cast<int>(j), CollisionKind::Robot});
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        const Body& a = bodies[i];
        const Body& b = bodies[j];
        if (a.frame < 0 || b.frame < 0) continue;
        const int apart = std::abs(link_joints[static_cast<std::size_t>(a.frame)] -
                                   link_joints[static_cast<std::size_t>(b.frame)]);
        if (apart >= 2) pairs.push_back({static_cast<int>(i), static_cast<int>(j), CollisionKind::Self});
      }
    }
  }

  bool has_robot() const { return robot.has_value(); }

  /// First obstacle hit by `geometry` at `pose`, or −1.
  int collide(const Geometry& geometry, const Eigen::Isometry3d& pose) const {
    if (objects.empty()) return -1;
    fcl::CollisionObjectd probe(geometry, pose);
    probe.computeAABB();
    CollideData data;
    manager.collide(&probe, &data, collide_callback);
    return data.obstacle;
  }

  /// Signed distance of one real body: clearance, or minus the deepest penetration. Exact
  /// when below `bound`; otherwise some value ≥ bound (obstacles farther are not measured).
  double signed_distance(const Geometry& geometry, const Eigen::Isometry3d& pose,
                         double bound = kInf) const {
    if (objects.empty()) return kInf;
    fcl::CollisionObjectd probe(geometry, pose);
    probe.computeAABB();
    DistanceData dist;
    dist.min = bound > 0.0 ? bound : 0.0;
    manager.distance(&probe, &dist, distance_callback);
    if (dist.min > 0.0) return dist.min;
    // Touching or overlapping (FCL's distance is then 0 or −1): measure the penetration.
    PenetrationData pen;
    manager.collide(&probe, &pen, penetration_callback);
    return pen.depth >= 0.0 ? -pen.depth : 0.0;
  }

  /// World pose of every body's primitive. `tool` is used by the carried body, `links` (one per
  /// collision link) by the link shapes; links may be empty when only the carried body is used.
  void frames(const Eigen::Isometry3d& tool, const std::vector<Pose>& links,
              std::vector<Eigen::Isometry3d>& out, bool carried_only) const {
    out.resize(bodies.size());
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const Body& b = bodies[i];
      if (b.frame < 0) {
        out[i] = tool * b.offset;
      } else if (!carried_only) {
        out[i] = to_isometry(links[static_cast<std::size_t>(b.frame)]) * b.offset;
      } else {
        out[i] = Eigen::Isometry3d::Identity();  // not checked in pose sweeps
      }
    }
  }

  /// Radius of the obstacle-free ball around x.
  double free_radius(const Eigen::Vector3d& x) const {
    double d = kInf;
    for (const Slab& b : slabs) d = std::min(d, point_distance(b, x));
    return d;
  }

  /// True when body i (grown by g) at `pose` certainly misses every obstacle, by the ball the
  /// clearance memory holds for it (re-measured where its centre has left that ball).
  bool surely_clear(std::size_t i, const Eigen::Isometry3d& pose, double g, Clearance* memory) const {
    if (memory == nullptr || slabs.empty()) return slabs.empty();
    const Eigen::Vector3d c = pose.translation();
    const double need = bodies[i].radius + g;
    if (memory->free[i] >= 0.0 && (c - memory->anchor[i]).norm() + need < memory->free[i]) return true;
    memory->anchor[i] = c;
    memory->free[i] = free_radius(c);
    return need < memory->free[i];
  }

  Clearance clearance() const {
    Clearance m;
    m.anchor.assign(bodies.size(), Eigen::Vector3d::Zero());
    m.free.assign(bodies.size(), -1.0);
    return m;
  }

  Geometry grown(std::size_t i, double g) const {
    return g > 0.0 ? make_geometry(bodies[i].kind, bodies[i].eroded, g) : bodies[i].eroded_geometry;
  }

  /// Body i (eroded, grown by g) against the obstacles.
  std::optional<Hit> check_body(std::size_t i, const std::vector<Eigen::Isometry3d>& world, double g,
                                Clearance* memory) const {
    if (surely_clear(i, world[i], g, memory)) return std::nullopt;
    const int o = collide(grown(i, g), world[i]);
    if (o >= 0) return Hit{static_cast<int>(i), o, CollisionKind::Obstacle};
    return std::nullopt;
  }

  /// Pair k: its first body eroded and grown by both growths, the second real.
  std::optional<Hit> check_pair(std::size_t k, const std::vector<Eigen::Isometry3d>& world,
                                const std::vector<double>& grow) const {
    const Pair& p = pairs[k];
    const auto a = static_cast<std::size_t>(p.first);
    const auto b = static_cast<std::size_t>(p.second);
    const double g = grow.empty() ? 0.0 : grow[a] + grow[b];
    // Bounding spheres, then enclosing boxes: most pairs are far apart most of the time.
    const double gap = (world[a].translation() - world[b].translation()).norm();
    if (gap > bodies[a].radius + g + bodies[b].real_radius) return std::nullopt;
    if (separated(world[a], enclosing_half(bodies[a].kind, bodies[a].eroded).array() + g,
                  world[b], enclosing_half(bodies[b].kind, bodies[b].size))) {
      return std::nullopt;
    }
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    const Geometry first = grown(a, g);
    fcl::collide(first.get(), world[a], bodies[b].real_geometry.get(), world[b], request, result);
    if (result.isCollision()) return Hit{p.first, p.second, p.kind};
    return std::nullopt;
  }

  /// Checks the eroded bodies, each grown by grow[i] (empty: not grown), against the obstacles
  /// and (unless carried_only) the body pairs. First hit or none. `memory` (optional) lets a
  /// path skip bodies far from every obstacle. `active` (optional; bodies, then pairs) leaves
  /// out the checks already proven clear.
  std::optional<Hit> check(const std::vector<Eigen::Isometry3d>& world, bool carried_only,
                           const std::vector<double>& grow = {}, Clearance* memory = nullptr,
                           const std::vector<char>* active = nullptr) const {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (carried_only && bodies[i].frame >= 0) continue;
      if (active && !(*active)[i]) continue;
      if (auto hit = check_body(i, world, grow.empty() ? 0.0 : grow[i], memory)) return hit;
    }
    if (carried_only) return std::nullopt;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (active && !(*active)[bodies.size() + k]) continue;
      if (auto hit = check_pair(k, world, grow)) return hit;
    }
    return std::nullopt;
  }

  /// min(bound, smallest signed distance of the bodies): exact when below `bound`.
  double min_distance(const std::vector<Eigen::Isometry3d>& world, bool carried_only,
                      double bound = kInf) const {
    double d = bound;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (carried_only && bodies[i].frame >= 0) continue;
      d = std::min(d, signed_distance(bodies[i].real_geometry, world[i], d));
    }
    return d;
  }

  Collision collision(const Hit& hit, Eigen::Index waypoint, double fraction) const {
    Collision c;
    c.waypoint = waypoint;
    c.fraction = fraction;
    c.body = bodies[static_cast<std::size_t>(hit.body)].name;
    c.obstacle = hit.kind == CollisionKind::Obstacle
                     ? boxes[static_cast<std::size_t>(hit.obstacle)].name
                     : bodies[static_cast<std::size_t>(hit.obstacle)].name;
    c.kind = hit.kind;
    return c;
  }

  /// A state along a path: the body frames at parameter t, plus what the bound needs.
  struct State {
    double t = 0.0;
    std::vector<Eigen::Isometry3d> world;
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    Eigen::VectorXd q;
    Eigen::Matrix<double, 6, Eigen::Dynamic> axes;  ///< joint axes (joint paths)
  };

  /// First collision strictly inside (a.t, b.t), `a` known free: conservative bisection.
  /// `eval` makes a state, `bound` the per-body growth between two states (empty: not trusted).
  std::optional<std::pair<double, Hit>> bisect(
      const State& a, const State& b, int depth, bool carried_only,
      const std::function<State(double)>& eval,
      const std::function<std::vector<double>(const State&, const State&)>& bound,
      Clearance& memory, const std::vector<char>* active = nullptr) const {
    const std::vector<double> grow = bound(a, b);
    if (!grow.empty()) {
      // Over every body, as without `active`: the inactive ones are clear all along anyway.
      const double largest = *std::max_element(grow.begin(), grow.end());
      if (largest <= resolution) return std::nullopt;
      if (!check(a.world, carried_only, grow, &memory, active)) return std::nullopt;
    }
    if (depth >= kMaxDepth) return std::nullopt;
    const State m = eval((a.t + b.t) / 2);
    if (auto left = bisect(a, m, depth + 1, carried_only, eval, bound, memory, active)) return left;
    if (auto hit = check(m.world, carried_only, {}, &memory, active)) return std::make_pair(m.t, *hit);
    return bisect(m, b, depth + 1, carried_only, eval, bound, memory, active);
  }

  /// What a sweep found, in path order: every colliding waypoint and the first collision.
  struct Findings {
    const Impl& scene;
    SweepReport report;
    std::set<Eigen::Index> colliding;
    Findings(const Impl& s, bool measure_distance) : scene(s) {
      report.min_distance = measure_distance ? kInf : std::numeric_limits<double>::quiet_NaN();
    }
    void note(Eigen::Index i, double fraction, const Hit& hit) {
      colliding.insert(i);
      if (report.collision_free) {
        report.collision_free = false;
        report.first = scene.collision(hit, i, fraction);
      }
    }
    SweepReport done() {
      report.colliding_waypoints.assign(colliding.begin(), colliding.end());
      return std::move(report);
    }
  };

  /// Runs a sweep over n waypoints. `at(i, t)` gives the state between waypoint i and i + 1.
  SweepReport sweep(Eigen::Index n, bool continuous, bool measure_distance, bool carried_only,
                    const std::function<State(Eigen::Index, double)>& at,
                    const std::function<std::vector<double>(const State&, const State&)>& bound) const {
    Findings found(*this, measure_distance);
    SweepReport& report = found.report;
    State previous;
    bool previous_free = false;
    Clearance memory = clearance();
    for (Eigen::Index i = 0; i < n; ++i) {
      State s = at(i, 0.0);
      // Only a distance below the path's minimum so far matters: the rest is pruned.
      if (measure_distance) {
        report.min_distance = min_distance(s.world, carried_only, report.min_distance);
      }
      const auto hit = check(s.world, carried_only, {}, &memory);
      // The segment (i − 1, i), now that both of its ends are known.
      // Checked even when waypoint i collides: the first contact may lie before it.
      if (continuous && i > 0 && previous_free) {
        const Eigen::Index seg = i - 1;
        State start = previous;
        start.t = 0.0;
        State end = s;
        end.t = 1.0;
        auto eval = [&](double t) { return at(seg, t); };
        if (auto inner = bisect(start, end, 0, carried_only, eval, bound, memory)) {
          found.note(seg, inner->first, inner->second);
        }
      }
      // Noticed in path order: waypoint i − 1, then segment (i − 1, i), then waypoint i.
      if (hit) found.note(i, 0.0, *hit);
      previous = std::move(s);
      previous_free = !hit;
    }
    return found.done();
  }

  /// A lower bound on the distance from eroded body i to every obstacle: per obstacle the
  /// better of the bounding sphere's and the enclosing box's face gaps.
  double body_clearance(std::size_t i, const std::vector<Eigen::Isometry3d>& world) const {
    const Body& b = bodies[i];
    const Eigen::Vector3d half = enclosing_half(b.kind, b.eroded);
    double best = kInf;
    for (const Slab& o : slabs) {
      const double sphere = point_distance(o, world[i].translation()) - b.radius;
      if (sphere >= best) continue;
      best = std::min(best, std::max(sphere, face_gap(world[i], half, o.axes, o.centre, o.half)));
    }
    return best;
  }

  /// The same for pair k: its first body eroded, the second real.
  double pair_clearance(std::size_t k, const std::vector<Eigen::Isometry3d>& world) const {
    const auto a = static_cast<std::size_t>(pairs[k].first);
    const auto b = static_cast<std::size_t>(pairs[k].second);
    const double sphere = (world[a].translation() - world[b].translation()).norm() -
                          bodies[a].radius - bodies[b].real_radius;
    return std::max(sphere, face_gap(world[a], enclosing_half(bodies[a].kind, bodies[a].eroded),
                                     world[b].linear(), world[b].translation(),
                                     enclosing_half(bodies[b].kind, bodies[b].size)));
  }

  /// Distance between pair k's first body (eroded) and second (real), by FCL.
  double pair_distance(std::size_t k, const std::vector<Eigen::Isometry3d>& world) const {
    const auto a = static_cast<std::size_t>(pairs[k].first);
    const auto b = static_cast<std::size_t>(pairs[k].second);
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(bodies[a].eroded_geometry.get(), world[a], bodies[b].real_geometry.get(), world[b],
                  request, result);
    return result.min_distance;
  }

  /// sweep() for joint paths with conservative advancement. Each check (a body against the
  /// obstacles, a pair) found clear at a waypoint gets a clearance c, a lower bound on its
  /// distance there; it is then proven clear, between the waypoints too, for as long as its
  /// motion bound (its joints' path length since, see prove) stays below c, and is neither checked nor
  /// bisected again until then. Waypoints where every check is proven clear cost no forward
  /// kinematics. The checks that do run are sweep()'s, in its order, so the verdicts agree.
  SweepReport sweep_advancing(const Eigen::MatrixXd& q, bool continuous, bool measure_distance,
                              const std::function<State(Eigen::Index, double)>& at,
                              const std::function<std::vector<double>(const State&, const State&)>& bound) const {
    const Eigen::Index n = q.rows();
    const Eigen::Index dof = q.cols();
    Findings found(*this, measure_distance);
    SweepReport& report = found.report;
    // travelled(i, j): path length of joint j from waypoint 0 to waypoint i.
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> travelled(n, dof);
    travelled.row(0).setZero();
    for (Eigen::Index i = 1; i < n; ++i) {
      travelled.row(i) = travelled.row(i - 1) + (q.row(i) - q.row(i - 1)).cwiseAbs();
    }
    const std::size_t items = bodies.size() + pairs.size();
    // proven[k]: the last waypoint through which check k is proven clear (−1: none).
    std::vector<Eigen::Index> proven(items, -1);
    std::vector<double> arm(static_cast<std::size_t>(dof));
    // Check k is clear at waypoint i with clearance c. A point x of its moving body moves at
    // |dx/dt| ≤ Σ_j |dq_j/dt| · dist(x, axis j), and dist(x, axis j) grows by no more than x
    // moves relative to joint j's frame, which only the joints after j do: so x moves at most
    // M = Σ_j A_j (r_j + M_{>j}) from the waypoint, A_j the path length of joint j since and
    // r_j the distance from axis j there. Proven through the last waypoint with M < c.
    auto prove = [&](std::size_t k, Eigen::Index i, double clearance, const State& s) {
      const Advance& adv = advance[k];
      const double c = clearance - 1e-9;  // far beyond rounding
      proven[k] = i;
      if (!(c > 0.0)) return;
      const Body& body = bodies[static_cast<std::size_t>(adv.body)];
      const Eigen::Vector3d centre = s.world[static_cast<std::size_t>(adv.body)].translation();
      for (int j = adv.first; j < adv.last; ++j) {
        const auto axis = s.axes.col(j);
        arm[static_cast<std::size_t>(j)] =
            (centre - axis.head<3>()).cross(axis.tail<3>()).norm() + body.real_radius;
      }
      auto motion = [&](Eigen::Index e) {
        double m = 0.0;
        for (int j = adv.last - 1; j >= adv.first; --j) {
          m += (travelled(e, j) - travelled(i, j)) * (arm[static_cast<std::size_t>(j)] + m);
        }
        return m;
      };
      Eigen::Index lo = i, hi = n - 1;  // the last e with motion(e) < c: motion(i) = 0
      while (lo < hi) {
        const Eigen::Index mid = hi - (hi - lo) / 2;
        if (motion(mid) < c) lo = mid; else hi = mid - 1;
      }
      proven[k] = lo;
      if (adv.body != carried_body || k != static_cast<std::size_t>(carried_body) || lo + 1 >= n) return;
      // The carried body against the obstacles, the check that runs most near the grid: the
      // bound above sums each joint's share, and the wrist's shares largely cancel in the
      // tool's real motion. From the tool's forward kinematics at each waypoint its real
      // displacement D from waypoint i is known exactly, so a segment stays clear while
      // D(start) + (that bound over the segment alone) < c.
      const Eigen::Isometry3d from = s.world[static_cast<std::size_t>(adv.body)];
      auto displacement = [&](Eigen::Index e) {
        const Eigen::Isometry3d at_e =
            to_isometry(robot->forward_kinematics(Eigen::VectorXd(q.row(e).transpose()))) * body.offset;
        return (at_e.translation() - from.translation()).norm() +
               body.radius * rotation_angle(from.linear(), at_e.linear());
      };
      double d = displacement(lo);
      for (Eigen::Index e = lo + 1; e < n; ++e) {
        double segment = 0.0, since = 0.0;  // this segment's bound; the whole bound since i
        for (int j = adv.last - 1; j >= adv.first; --j) {
          const double arm_now = arm[static_cast<std::size_t>(j)] + since;  // arm at any time
          since += (travelled(e, j) - travelled(i, j)) * arm_now;
          segment += (travelled(e, j) - travelled(e - 1, j)) * (arm_now + segment);
        }
        if (!(d + segment < c)) break;
        proven[k] = e;
        if (e + 1 < n) d = displacement(e);
      }
    };
    std::vector<char> active(items, 0);
    std::vector<Eigen::Index> exact_after(items, 0);
    Eigen::Index all_proven = -1;  // min over proven
    Clearance memory = clearance();
    State previous;
    Eigen::Index previous_index = -1;
    bool previous_free = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i <= all_proven && !measure_distance) {
        previous_free = true;
        continue;
      }
      State s = at(i, 0.0);
      if (measure_distance) report.min_distance = min_distance(s.world, false, report.min_distance);
      bool any = false;
      for (std::size_t k = 0; k < items; ++k) {
        active[k] = proven[k] < i;
        any = any || active[k];
      }
      if (!any) {
        previous_free = true;
        previous = std::move(s);
        previous_index = i;
        continue;
      }
      if (continuous && i > 0 && previous_free) {
        const Eigen::Index seg = i - 1;
        if (previous_index != seg) previous = at(seg, 0.0);
        State start = std::move(previous);
        start.t = 0.0;
        State end = s;
        end.t = 1.0;
        auto eval = [&](double t) { return at(seg, t); };
        if (auto inner = bisect(start, end, 0, false, eval, bound, memory, &active)) {
          found.note(seg, inner->first, inner->second);
        }
      }
      std::optional<Hit> hit;
      for (std::size_t k = 0; k < items && !hit; ++k) {
        if (!active[k]) continue;
        const bool body = k < bodies.size();
        hit = body ? check_body(k, s.world, 0.0, &memory) : check_pair(k - bodies.size(), s.world, {});
        if (hit) break;
        double c = body ? body_clearance(k, s.world) : pair_clearance(k - bodies.size(), s.world);
        // Near contact the bounding boxes say little (a tilted tile in the opening): FCL's
        // distance then, less its tolerance, unless it has lately proven next to nothing.
        if (c < kExactBelow && i >= exact_after[k]) {
          const double d = body ? signed_distance(bodies[k].eroded_geometry, s.world[k], kExactBelow)
                                : pair_distance(k - bodies.size(), s.world);
          c = std::max(c, 0.999 * d - 1e-5);
          prove(k, i, c, s);
          if (proven[k] - i < 4) exact_after[k] = i + 8;
        } else {
          prove(k, i, c, s);
        }
      }
      if (hit) found.note(i, 0.0, *hit);
      // While the frames are at hand, renew the proofs about to end, so that fewer waypoints
      // need frames of their own. A positive clearance proves waypoint i by itself.
      for (std::size_t k = 0; k < items && !hit; ++k) {
        if (active[k] || proven[k] >= i + kRenew) continue;
        const double c = k < bodies.size() ? body_clearance(k, s.world)
                                           : pair_clearance(k - bodies.size(), s.world);
        if (!(c > 0.0)) continue;
        const Eigen::Index before = proven[k];
        prove(k, i, c, s);
        proven[k] = std::max(before, proven[k]);
      }
      all_proven = *std::min_element(proven.begin(), proven.end());
      previous = std::move(s);
      previous_index = i;
      previous_free = !hit;
    }
    return found.done();
  }
};

Scene::Scene() : impl_(std::make_unique<Impl>()) {}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

Scene::Scene(const Scene& other) : impl_(std::make_unique<Impl>()) {
  for (const OrientedBox& b : other.impl_->boxes) impl_->add(b);
  impl_->manager.setup();
  impl_->carried = other.impl_->carried;
  impl_->link_shapes = other.impl_->link_shapes;
  impl_->link_names = other.impl_->link_names;
  impl_->link_joints = other.impl_->link_joints;
  impl_->holding = other.impl_->holding;
  impl_->robot_checks = other.impl_->robot_checks;
  impl_->robot = other.impl_->robot;
  impl_->tolerance = other.impl_->tolerance;
  impl_->resolution = other.impl_->resolution;
  impl_->rebuild_bodies();
}

Scene& Scene::operator=(const Scene& other) {
  if (this != &other) *this = Scene(other);
  return *this;
}

void Scene::add_obstacle(const OrientedBox& box) {
  impl_->add(box);
  impl_->manager.setup();
}

void Scene::add_obstacles(const std::vector<OrientedBox>& boxes) {
  // Validate all first, so a bad box leaves the scene unchanged.
  std::unordered_set<std::string> seen = impl_->names;
  for (const OrientedBox& b : boxes) {
    if (b.name.empty()) throw std::invalid_argument("Scene.add_obstacles: every box needs a name");
    validate_box(b, "Scene.add_obstacles: obstacle");
    if (!seen.insert(b.name).second) {
      throw std::invalid_argument("Scene.add_obstacles: duplicate obstacle name '" + b.name + "'");
    }
  }
  for (const OrientedBox& b : boxes) impl_->add(b);
  impl_->manager.setup();
}

const std::vector<OrientedBox>& Scene::obstacles() const { return impl_->boxes; }

void Scene::set_carried(const OrientedBox& component_in_tool_frame) {
  validate_box(component_in_tool_frame, "Scene.set_carried: component");
  impl_->carried = component_in_tool_frame;
  impl_->carried->pose.orientation.normalize();
  impl_->rebuild_bodies();
}

const std::optional<OrientedBox>& Scene::carried() const { return impl_->carried; }

void Scene::clear_carried() {
  impl_->carried.reset();
  impl_->rebuild_bodies();
}

void Scene::set_contact_tolerance(double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0.0) {
    throw std::invalid_argument("Scene.set_contact_tolerance: tolerance must be >= 0 and finite, got " +
                                std::to_string(tolerance));
  }
  impl_->tolerance = tolerance;
  impl_->rebuild_bodies();
}

double Scene::contact_tolerance() const { return impl_->tolerance; }

void Scene::set_resolution(double resolution) {
  if (!(std::isfinite(resolution) && resolution >= kMinResolution)) {
    std::ostringstream s;
    s << "Scene.set_resolution: resolution must be finite and >= " << kMinResolution
      << " m, got " << resolution;
    throw std::invalid_argument(s.str());
  }
  impl_->resolution = resolution;
}

double Scene::resolution() const { return impl_->resolution; }

std::optional<Collision> Scene::check_pose(const Pose& tool_pose) const {
  if (!impl_->carried) throw std::runtime_error("Scene.check_pose: no carried component (call set_carried)");
  validate_pose(tool_pose, "Scene.check_pose: tool_pose");
  std::vector<Eigen::Isometry3d> world;
  impl_->frames(to_isometry(tool_pose), {}, world, true);
  if (auto hit = impl_->check(world, true)) return impl_->collision(*hit, 0, 0.0);
  return std::nullopt;
}

double Scene::distance(const Pose& tool_pose) const {
  if (!impl_->carried) throw std::runtime_error("Scene.distance: no carried component (call set_carried)");
  validate_pose(tool_pose, "Scene.distance: tool_pose");
  std::vector<Eigen::Isometry3d> world;
  impl_->frames(to_isometry(tool_pose), {}, world, true);
  return impl_->min_distance(world, true);
}

SweepReport Scene::sweep_poses(const std::vector<Pose>& tool_path, bool continuous,
                               bool measure_distance) const {
  if (!impl_->carried) throw std::runtime_error("Scene.sweep_poses: no carried component (call set_carried)");
  if (tool_path.empty()) throw std::invalid_argument("Scene.sweep_poses: tool_path is empty");
  for (std::size_t i = 0; i < tool_path.size(); ++i) {
    validate_pose(tool_path[i], "Scene.sweep_poses: tool_path waypoint " + std::to_string(i));
  }
  const Impl& impl = *impl_;
  const Body& tile = impl.bodies[static_cast<std::size_t>(impl.carried_body)];
  auto at = [&](Eigen::Index i, double t) {
    Impl::State s;
    s.t = t;
    const Pose& a = tool_path[static_cast<std::size_t>(i)];
    Pose p = a;
    if (t > 0.0) {
      const Pose& b = tool_path[static_cast<std::size_t>(i + 1)];
      p.position = a.position + t * (b.position - a.position);
      p.orientation = a.orientation.normalized().slerp(t, b.orientation.normalized());
    }
    s.tool = to_isometry(p);
    impl.frames(s.tool, {}, s.world, true);
    return s;
  };
  // Tool origin moves linearly, the frame turns by the slerp angle: no point of the carried
  // body moves more than |Δp| + reach·Δθ.
  auto bound = [&](const Impl::State& a, const Impl::State& b) {
    std::vector<double> grow(impl.bodies.size(), 0.0);
    grow[static_cast<std::size_t>(impl.carried_body)] =
        (b.tool.translation() - a.tool.translation()).norm() +
        tile.reach * rotation_angle(a.tool.linear(), b.tool.linear());
    return grow;
  };
  return impl.sweep(static_cast<Eigen::Index>(tool_path.size()), continuous, measure_distance, true,
                    at, bound);
}

void Scene::set_robot(const Robot& robot) {
  impl_->robot = robot;
  impl_->link_shapes = robot.collision_shapes();
  impl_->link_names = robot.collision_links();
  impl_->link_joints = robot.collision_link_joints();
  impl_->holding.clear();
  if (!impl_->link_names.empty()) impl_->holding.push_back(impl_->link_names.back());
  for (const LinkShape& s : impl_->link_shapes) {
    if (std::find(impl_->link_names.begin(), impl_->link_names.end(), s.link) ==
        impl_->link_names.end()) {
      throw std::invalid_argument("Scene.set_robot: shape of link '" + s.link +
                                  "' is not among the robot's collision links");
    }
  }
  impl_->rebuild_bodies();
}

bool Scene::has_robot() const { return impl_->robot.has_value(); }

void Scene::clear_robot() {
  impl_->robot.reset();
  impl_->link_shapes.clear();
  impl_->link_names.clear();
  impl_->link_joints.clear();
  impl_->holding.clear();
  impl_->rebuild_bodies();
}

void Scene::set_holding_links(const std::vector<std::string>& links) {
  if (!impl_->robot) throw std::runtime_error("Scene.set_holding_links: no robot (call set_robot)");
  for (const std::string& link : links) {
    if (std::find(impl_->link_names.begin(), impl_->link_names.end(), link) ==
        impl_->link_names.end()) {
      throw std::invalid_argument("Scene.set_holding_links: '" + link +
                                  "' is not among the robot's collision links");
    }
  }
  impl_->holding = links;
  impl_->rebuild_bodies();
}

const std::vector<std::string>& Scene::holding_links() const { return impl_->holding; }

void Scene::set_robot_checks(bool enabled) {
  impl_->robot_checks = enabled;
  impl_->rebuild_bodies();
}

bool Scene::robot_checks() const { return impl_->robot_checks; }

TubeReport Scene::check_cylinder(const GeneralizedCylinder& gc, int boundary_samples) const {
  detail::check_range("Scene.check_cylinder", "boundary_samples", boundary_samples, 3, 16);
  TubeReport report;
  const Impl& impl = *impl_;
  const Eigen::Index n = gc.sections();
  if (impl.objects.empty() || n < 2) return report;
  const int k = boundary_samples;
  // Boundary rings, one per section.
  // Boundary rings, one per section, made only for the chunks that need them.
  std::vector<std::vector<Eigen::Vector3d>> rings(static_cast<std::size_t>(n));
  auto make_rings = [&](Eigen::Index first, Eigen::Index last) {  // sections [first, last]
    const Positions mesh = gc.mesh(k, first, last + 1);
    for (Eigen::Index s = first; s <= last; ++s) {
      auto& ring = rings[static_cast<std::size_t>(s)];
      if (!ring.empty()) continue;
      ring.reserve(static_cast<std::size_t>(k));
      for (int j = 0; j < k; ++j) ring.push_back(mesh.row((s - first) * k + j).transpose());
    }
  };
  auto candidates_in = [&](const Eigen::AlignedBox3d& box) {
    const Eigen::Vector3d extent = box.sizes().cwiseMax(1e-9);
    fcl::CollisionObjectd probe(std::make_shared<fcl::Boxd>(extent),
                                Eigen::Isometry3d(Eigen::Translation3d(box.center())));
    probe.computeAABB();
    CandidateData candidates;
    impl.manager.collide(&probe, &candidates, candidate_callback);
    return candidates.obstacles;
  };
  // Faces of a slab (two rings of k, the second offset by k): side quads as triangles and the
  // two caps as fans. GJK reads only the vertices (≤ 32: FCL searches them all).
  auto faces = std::make_shared<std::vector<int>>();
  for (int j = 0; j < k; ++j) {
    const int a = j, b = (j + 1) % k;
    for (int t : {3, a, b, k + b, 3, a, k + b, k + a}) faces->push_back(t);
  }
  for (int j = 1; j + 1 < k; ++j) {
    for (int t : {3, 0, j + 1, j, 3, k, k + j, k + j + 1}) faces->push_back(t);
  }
  const int face_count = 2 * k + 2 * (k - 2);
  // Chunks of slabs share one broadphase query over their bounding box.
  constexpr Eigen::Index kChunk = 16;
  std::vector<int> meeting;
  for (Eigen::Index c = 0; c + 1 < n; c += kChunk) {
    const Eigen::Index last = std::min(c + kChunk, n - 1);  // slabs c .. last − 1
    // First a box from the axis and each section's radius bound (it holds the rings): most
    // chunks meet nothing and need no rings at all.
    Eigen::AlignedBox3d coarse;
    for (Eigen::Index s = c; s <= last; ++s) {
      const Eigen::Vector3d g = gc.axis().row(s).transpose();
      const double r = gc.radius_bound(s);
      coarse.extend(g - Eigen::Vector3d::Constant(r));
      coarse.extend(g + Eigen::Vector3d::Constant(r));
    }
    if (candidates_in(coarse).empty()) continue;
    make_rings(c, last);
    Eigen::AlignedBox3d box;
    for (Eigen::Index s = c; s <= last; ++s) {
      for (const auto& p : rings[static_cast<std::size_t>(s)]) box.extend(p);
    }
    CandidateData candidates;
    candidates.obstacles = candidates_in(box);
    if (candidates.obstacles.empty()) continue;
    std::sort(candidates.obstacles.begin(), candidates.obstacles.end());
    for (Eigen::Index s = c; s < last; ++s) {
      const auto& ring = rings[static_cast<std::size_t>(s)];
      const auto& next = rings[static_cast<std::size_t>(s + 1)];
      // Only obstacles that no face axis of theirs (nor a world axis) separates from the
      // slab's vertices go to GJK: a separating axis proves the hull misses the box.
      meeting.clear();
      for (const int o : candidates.obstacles) {
        if (!vertices_separated(impl.slabs[static_cast<std::size_t>(o)], ring, next)) {
          meeting.push_back(o);
        }
      }
      if (meeting.empty()) continue;
      auto vertices = std::make_shared<std::vector<Eigen::Vector3d>>(ring);
      vertices->insert(vertices->end(), next.begin(), next.end());
      const fcl::Convexd slab(vertices, face_count, faces);
      for (const int o : meeting) {
        const fcl::CollisionObjectd& obstacle = *impl.objects[static_cast<std::size_t>(o)];
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        fcl::collide(&slab, Eigen::Isometry3d::Identity(), obstacle.collisionGeometry().get(),
                     obstacle.getTransform(), request, result);
        if (result.isCollision()) {
          report.collision_free = false;
          report.collisions.push_back({s, impl.boxes[static_cast<std::size_t>(o)].name});
        }
      }
    }
  }
  return report;
}

namespace {

void check_q(const Robot& robot, const Eigen::VectorXd& q, const std::string& what) {
  if (q.size() != robot.dof()) {
    throw std::invalid_argument(what + ": q has " + std::to_string(q.size()) +
                                " values, the robot has " + std::to_string(robot.dof()) + " joints");
  }
  if (!q.allFinite()) throw std::invalid_argument(what + ": q is not finite");
}

}  // namespace

std::optional<Collision> Scene::check_configuration(const Eigen::VectorXd& q) const {
  if (!impl_->robot) throw std::runtime_error("Scene.check_configuration: no robot (call set_robot)");
  check_q(*impl_->robot, q, "Scene.check_configuration");
  std::vector<Eigen::Isometry3d> world;
  impl_->frames(to_isometry(impl_->robot->forward_kinematics(q)), impl_->robot->link_poses(q),
                world, false);
  if (auto hit = impl_->check(world, false)) return impl_->collision(*hit, 0, 0.0);
  return std::nullopt;
}

std::optional<Collision> Scene::check_robot_clearance(const Eigen::VectorXd& q,
                                                     double clearance) const {
  if (!impl_->robot) throw std::runtime_error("Scene.check_robot_clearance: no robot (call set_robot)");
  check_q(*impl_->robot, q, "Scene.check_robot_clearance");
  if (!std::isfinite(clearance) || clearance < 0.0) {
    throw std::invalid_argument("Scene.check_robot_clearance: clearance must be finite and >= 0, got " +
                                std::to_string(clearance));
  }
  if (!impl_->robot_checks) return std::nullopt;
  std::vector<Eigen::Isometry3d> world;
  impl_->frames(to_isometry(impl_->robot->forward_kinematics(q)), impl_->robot->link_poses(q),
                world, false);
  // A pair is grown by the sum of its bodies' growths: the carried component's pairs by the
  // tolerance (back to the real shape) plus the clearance; self pairs keep
  // check_configuration's rule.
  std::vector<double> grow(impl_->bodies.size(), 0.0);
  if (impl_->carried_body >= 0) {
    grow[static_cast<std::size_t>(impl_->carried_body)] = impl_->tolerance + clearance;
  }
  for (std::size_t k = 0; k < impl_->pairs.size(); ++k) {
    if (auto hit = impl_->check_pair(k, world, grow)) return impl_->collision(*hit, 0, 0.0);
  }
  return std::nullopt;
}

double Scene::distance_configuration(const Eigen::VectorXd& q) const {
  if (!impl_->robot) throw std::runtime_error("Scene.distance_configuration: no robot (call set_robot)");
  check_q(*impl_->robot, q, "Scene.distance_configuration");
  std::vector<Eigen::Isometry3d> world;
  impl_->frames(to_isometry(impl_->robot->forward_kinematics(q)), impl_->robot->link_poses(q),
                world, false);
  return impl_->min_distance(world, false);
}

SweepReport Scene::sweep_joints(const Eigen::MatrixXd& q_path, bool continuous,
                                bool measure_distance) const {
  if (!impl_->robot) throw std::runtime_error("Scene.sweep_joints: no robot (call set_robot)");
  const Robot& robot = *impl_->robot;
  if (q_path.rows() == 0) throw std::invalid_argument("Scene.sweep_joints: q_path is empty");
  if (q_path.cols() != robot.dof()) {
    throw std::invalid_argument("Scene.sweep_joints: q_path has " + std::to_string(q_path.cols()) +
                                " columns, the robot has " + std::to_string(robot.dof()) + " joints");
  }
  for (Eigen::Index i = 0; i < q_path.rows(); ++i) {
    if (!q_path.row(i).allFinite()) {
      throw std::invalid_argument("Scene.sweep_joints: q_path row " + std::to_string(i) +
                                  " is not finite");
    }
  }
  const Impl& impl = *impl_;
  auto at = [&](Eigen::Index i, double t) {
    Impl::State s;
    s.t = t;
    s.q = q_path.row(i).transpose();
    if (t > 0.0) s.q += t * (q_path.row(i + 1).transpose() - s.q);
    Pose tool;
    const std::vector<Pose> links = robot.link_poses(s.q, tool, &s.axes);
    s.tool = to_isometry(tool);
    impl.frames(s.tool, links, s.world, false);
    return s;
  };
  // Chord bound per body from its primitive's centre and rotation, trusted only on short
  // joint sub-segments (see scene.hpp).
  auto bound = [&](const Impl::State& a, const Impl::State& b) {
    std::vector<double> grow;
    if ((b.q - a.q).cwiseAbs().maxCoeff() > kJointTrust) return grow;
    grow.resize(impl.bodies.size());
    for (std::size_t k = 0; k < impl.bodies.size(); ++k) {
      grow[k] = kJointMargin * ((b.world[k].translation() - a.world[k].translation()).norm() +
                                impl.bodies[k].radius *
                                    rotation_angle(a.world[k].linear(), b.world[k].linear()));
    }
    return grow;
  };
  if (impl.advance.empty()) return impl.sweep(q_path.rows(), continuous, measure_distance, false, at, bound);
  return impl.sweep_advancing(q_path, continuous, measure_distance, at, bound);
}


}  // namespace gco
