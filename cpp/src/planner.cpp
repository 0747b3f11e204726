#include "gco/planner.hpp"

#include "bounds.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace gco {

const char* to_string(Method method) {
  switch (method) {
    case Method::GC: return "GC";
    case Method::GCO: return "GCO";
    case Method::GCT: return "GCT";
    case Method::GCOT: return "GCOT";
  }
  return "?";
}

const char* to_string(StartCase start_case) {
  switch (start_case) {
    case StartCase::InsideCylinder: return "inside";
    case StartCase::Coplanar: return "coplanar";
    case StartCase::Outside: return "outside";
  }
  return "?";
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Ok: return "ok";
    case PlanStatus::IkFailed: return "ik_failed";
    case PlanStatus::Collision: return "collision";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

void check_pose(const Pose& pose, const char* what) {
  if (!pose.position.allFinite() || !pose.orientation.coeffs().allFinite()) {
    throw std::invalid_argument(std::string(what) + " pose has a non-finite value");
  }
  if (std::abs(pose.orientation.norm() - 1.0) > 1e-6) {
    throw std::invalid_argument(std::string(what) + " orientation is not a unit quaternion");
  }
}

void check_set(const AlignedSet& set) {
  if (set.demonstrations() < 3) {
    throw std::invalid_argument("the planner needs at least 3 aligned demonstrations, got " +
                                std::to_string(set.demonstrations()));
  }
  detail::check_range<std::size_t>("planner", "demonstrations", set.demonstrations(), 3,
                                   kMaxDemonstrations);
  if (set.orientations.size() != set.positions.size()) {
    throw std::invalid_argument("aligned set has " + std::to_string(set.positions.size()) +
                                " position tracks but " + std::to_string(set.orientations.size()) +
                                " orientation tracks");
  }
}

/// Mean distance between consecutive samples of all demonstrations.
double mean_spacing(const AlignedSet& set) {
  double total = 0;
  Eigen::Index count = 0;
  for (const auto& p : set.positions) {
    for (Eigen::Index i = 1; i < p.rows(); ++i) total += (p.row(i) - p.row(i - 1)).norm();
    count += std::max<Eigen::Index>(p.rows() - 1, 0);
  }
  return count > 0 ? total / static_cast<double>(count) : 0.0;
}

/// The spacing of connecting lines: the option, or the demonstrations' mean spacing.
double connection_spacing(const PlannerOptions& options, const AlignedSet& set) {
  if (options.connection_spacing > 0) return options.connection_spacing;
  const double mean = mean_spacing(set);
  return mean > 0 ? mean : 1e-2;
}

/// `count` points from a towards b, a included, b excluded.
Positions line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Index count) {
  Positions out(count, 3);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(count);
    out.row(i) = ((1 - u) * a + u * b).transpose();
  }
  return out;
}

Eigen::Index line_samples(double length, double spacing, Eigen::Index minimum = 2) {
  const double count = std::ceil(length / spacing);
  if (!(count <= static_cast<double>(kMaxConnectionSamples))) {
    std::ostringstream s;
    s << "connection spacing " << spacing << " m is below the line length / "
      << kMaxConnectionSamples << " (" << length << " m / " << kMaxConnectionSamples << ")";
    throw std::invalid_argument(s.str());
  }
  return std::max<Eigen::Index>(minimum, static_cast<Eigen::Index>(count));
}

// ------------------------------------------------------------------------ goal anchoring
/// w of the goal anchoring (PlannerOptions::anchor_goal) for each row of a reproduction whose
/// row i lies on section first + i: 1 keeps the reproduced offset, 0 is on the anchored axis.
Eigen::VectorXd anchor_weights(const GeneralizedCylinder& gc, Eigen::Index first,
                               const PlannerOptions& options) {
  const Eigen::Index last = gc.sections() - 1;
  const Eigen::Index rows = last - first + 1;
  Eigen::VectorXd remaining(rows);
  remaining(rows - 1) = 0.0;
  for (Eigen::Index i = rows - 2; i >= 0; --i) {
    remaining(i) = remaining(i + 1) + (gc.axis().row(first + i + 1) - gc.axis().row(first + i)).norm();
  }
  double length = options.anchor_length, hold = options.anchor_hold;
  const double span = length + hold;
  if (remaining(0) < span && span > 0) {  // a short path: both shrink in proportion
    length *= remaining(0) / span;
    hold *= remaining(0) / span;
  }
  Eigen::VectorXd w(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double u = length > 0 ? std::clamp((remaining(i) - hold) / length, 0.0, 1.0)
                                : (remaining(i) > hold ? 1.0 : 0.0);
    w(i) = u * u * (3.0 - 2.0 * u);
  }
  w(rows - 1) = 0.0;
  return w;
}

/// The first row the goal anchoring moves (w < 1); w.size() when none.
Eigen::Index first_anchored(const Eigen::VectorXd& w) {
  Eigen::Index row = 0;
  while (row < w.size() && w(row) >= 1.0) ++row;
  return row;
}

/// Eq. 3-5 with η faded to 0 and the axis end moved onto the seat (rows of `reproduced` lie on
/// sections first, first + 1, ...).
/// The seat also ends the approach along the plane normal: an anchored waypoint (w < 1) never
/// passes it (noisy demonstrations, each translated by its own noisy end, dip below it, and a
/// tile below its seat is inside the flanges).
void anchor_positions(const GeneralizedCylinder& gc, Eigen::Index first, const Eigen::VectorXd& w,
                      const Eigen::Vector3d& seat, const Eigen::Vector3d& plane_normal,
                      Positions& reproduced) {
  const Eigen::Index last = gc.sections() - 1;
  const Eigen::RowVector3d shift = seat.transpose() - gc.axis().row(last);
  // The side the approach arrives from: where the axis is where anchoring begins.
  const Eigen::Index begin = std::min(first_anchored(w), w.size() - 1);
  const Eigen::Vector3d n = plane_normal.normalized();
  const double side = n.dot(gc.axis().row(first + begin).transpose() - gc.axis().row(last).transpose());
  const Eigen::Vector3d toward = side >= 0 ? n : Eigen::Vector3d(-n);
  for (Eigen::Index i = 0; i < reproduced.rows(); ++i) {
    const Eigen::RowVector3d axis = gc.axis().row(first + i);
    reproduced.row(i) = axis + w(i) * (reproduced.row(i) - axis) + (1.0 - w(i)) * shift;
    if (w(i) < 1.0) {
      // Onto the seat's normal line: a component lowered between its supports moves along the
      // normal, and the demos' mean drifts sideways there when their ends spread.
      const Eigen::Vector3d d = reproduced.row(i).transpose() - seat;
      const double along = n.dot(d);
      const Eigen::Vector3d moved = seat + along * n + w(i) * (d - along * n);
      const double past = toward.dot(moved - seat);
      reproduced.row(i) = (past < 0 ? Eigen::Vector3d(moved - past * toward) : moved).transpose();
    }
  }
}

/// The seated orientation turned by the one of `symmetry` equivalent yaws about `normal` that
/// is nearest to the demonstrations' mean final orientation.
Eigen::Quaterniond seat_orientation(const GeneralizedCylinder& gc, const Eigen::Quaterniond& seat,
                                    const Eigen::Vector3d& normal, int symmetry) {
  const auto& demos = gc.demonstrations().orientations;
  if (symmetry <= 1 || demos.empty() || demos.front().rows() == 0) return seat;
  Quaternions ends(static_cast<Eigen::Index>(demos.size()), 4);
  for (std::size_t k = 0; k < demos.size(); ++k) {
    ends.row(static_cast<Eigen::Index>(k)) = demos[k].row(demos[k].rows() - 1);
  }
  const Eigen::Quaterniond mean = average_quaternion(ends);
  Eigen::Quaterniond best = seat;
  double best_angle = 4.0;
  for (int k = 0; k < symmetry; ++k) {
    const Eigen::Quaterniond turned =
        Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * M_PI * k / symmetry, normal.normalized())) * seat;
    const double angle = 2.0 * std::acos(std::min(1.0, std::abs(turned.coeffs().dot(mean.coeffs()))));
    if (angle < best_angle - 1e-12) {
      best_angle = angle;
      best = turned;
    }
  }
  return best.normalized();
}

/// Slerps the rows from `offset` on toward the seated orientation by 1 − w.
void anchor_orientations(const Eigen::VectorXd& w, Eigen::Index offset, const Eigen::Quaterniond& seat,
                         Quaternions& orientations) {
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const Eigen::Quaterniond q = quaternion_at(orientations, offset + i);
    set_quaternion(orientations, offset + i, q.slerp(1.0 - w(i), seat).normalized());
  }
}

}  // namespace

AlignedSet translate_to_target(const AlignedSet& demonstrations, const Eigen::Vector3d& target) {
  check_set(demonstrations);
  if (!target.allFinite()) throw std::invalid_argument("target position has a non-finite value");
  AlignedSet out = demonstrations;
  for (auto& p : out.positions) {
    if (p.rows() == 0) throw std::invalid_argument("aligned set has an empty demonstration");
    const Eigen::RowVector3d shift = target.transpose() - p.row(p.rows() - 1);
    p.rowwise() += shift;
  }
  return out;
}

AlignedSet connect_start(const AlignedSet& demonstrations, const Pose& start, double spacing) {
  check_set(demonstrations);
  check_pose(start, "start");
  if (!(spacing > 0 && std::isfinite(spacing))) {
    throw std::invalid_argument("connection spacing must be finite and positive");
  }
  // One line length for all, set by the farthest demo start, keeps the set aligned by index.
  double longest = 0;
  for (const auto& p : demonstrations.positions) {
    longest = std::max(longest, (p.row(0).transpose() - start.position).norm());
  }
  const Eigen::Index count = line_samples(longest, spacing);
  AlignedSet out;
  for (std::size_t i = 0; i < demonstrations.demonstrations(); ++i) {
    const Positions& p = demonstrations.positions[i];
    const Quaternions& q = demonstrations.orientations[i];
    Positions joined(count + p.rows(), 3);
    joined.topRows(count) = line(start.position, p.row(0).transpose(), count);
    joined.bottomRows(p.rows()) = p;
    out.positions.push_back(std::move(joined));
    if (q.rows() == 0) {
      out.orientations.emplace_back();
      continue;
    }
    Quaternions joined_q(count + q.rows(), 4);
    const Eigen::Quaterniond first = quaternion_at(q, 0);
    for (Eigen::Index k = 0; k < count; ++k) {
      const double u = static_cast<double>(k) / static_cast<double>(count);
      set_quaternion(joined_q, k, start.orientation.slerp(u, first));
    }
    joined_q.bottomRows(q.rows()) = q;
    out.orientations.push_back(std::move(joined_q));
  }
  return out;
}

Planner::Planner(Robot robot, Scene scene) : robot_(std::move(robot)), scene_(std::move(scene)) {
  // Validate with the very robot (and base pose) the IK solves for.
  if (scene_.has_robot()) scene_.set_robot(robot_);
}

StartCheck Planner::check_start(const Pose& start, const PlannerOptions& options,
                                const Eigen::VectorXd& seed_q) const {
  check_pose(start, "start");
  if (seed_q.size() != 0 && seed_q.size() != robot_.dof()) {
    throw std::invalid_argument("IK seed has " + std::to_string(seed_q.size()) +
                                " joints, the robot has " + std::to_string(robot_.dof()));
  }
  // The robot stands at the start pose holding the component: that pose in full, for every
  // method, so position-only methods start from the real orientation too.
  IkOptions full = options.ik;
  full.seed = options.seed;
  full.orientation_weight = 1.0;
  StartCheck out;
  out.ik = robot_.inverse_kinematics(start, seed_q.size() ? seed_q : robot_.nominal_configuration(), full);
  if (out.ik.ok() && scene_.has_robot()) {
    out.robot_contact = scene_.check_robot_clearance(out.ik.q, options.start_clearance);
  }
  return out;
}

Plan Planner::plan_from_joints(const AlignedSet& demonstrations, const Eigen::VectorXd& start_q,
                               const Pose& target, const PlannerOptions& options) const {
  return plan(demonstrations, robot_.forward_kinematics(start_q), target, options, start_q);
}

Plan Planner::plan(const AlignedSet& demonstrations, const Pose& start, const Pose& target,
                   const PlannerOptions& options, const Eigen::VectorXd& seed_q) const {
  check_set(demonstrations);
  check_pose(start, "start");
  check_pose(target, "target");
  if (seed_q.size() != 0 && seed_q.size() != robot_.dof()) {
    throw std::invalid_argument("IK seed has " + std::to_string(seed_q.size()) +
                                " joints, the robot has " + std::to_string(robot_.dof()));
  }
  options.check();
  if (options.guide >= static_cast<int>(demonstrations.demonstrations())) {
    throw std::invalid_argument("guide demonstration " + std::to_string(options.guide) +
                                " does not exist (the set has " +
                                std::to_string(demonstrations.demonstrations()) + ")");
  }
  if (options.validate && !scene_.has_robot() && !scene_.carried()) {
    throw std::invalid_argument(
        "validation needs a scene with the robot or a carried component (or validate = false)");
  }
  const bool adapt = options.method == Method::GCT || options.method == Method::GCOT;
  const bool oriented = options.method == Method::GCO || options.method == Method::GCOT;
  // A start (or an adapted target) beyond the arm's reach is bad input, said up front rather
  // than after solving every waypoint of a line towards it. One IK iteration tells.
  IkOptions probe = options.ik;
  probe.max_iterations = 1;
  probe.restarts = 0;
  const Eigen::VectorXd nominal = robot_.nominal_configuration();
  for (const auto& [pose, what] : {std::pair{&start, "start"}, std::pair{&target, "target"}}) {
    if (pose == &target && !adapt) continue;  // GC and GCO take only its orientation
    if (robot_.inverse_kinematics(*pose, nominal, probe).status == IkStatus::Unreachable) {
      std::ostringstream s;
      s << what << " position is beyond the robot's reach (" << robot_.reach()
        << " m from its first joint)";
      throw std::invalid_argument(s.str());
    }
  }

  Plan plan;
  plan.method = options.method;

  // Encode (Fig. 9), with the adaptation of Fig. 16 for the T methods.
  auto t = Clock::now();
  AlignedSet set = adapt ? translate_to_target(demonstrations, target.position) : demonstrations;
  GeneralizedCylinder gc = GeneralizedCylinder::encode(set, options.cylinder);
  const Eigen::Vector3d p0 = start.position;
  const Eigen::Vector3d tangent0 = gc.frame(0).col(0);
  const double off_plane = std::abs(tangent0.dot(p0 - gc.axis().row(0).transpose()));
  const std::optional<Eigen::Index> inside = gc.section_of(p0);

  // Γ(s) + ρ (D''(s) − Γ(s)): the shift toward the corrective demonstration (Eq. 10).
  const auto guided = [&](const GeneralizedCylinder& cylinder, Eigen::Index s) {
    const Eigen::Vector3d axis = cylinder.axis().row(s).transpose();
    const Eigen::Vector3d demo =
        cylinder.demonstrations().positions[static_cast<std::size_t>(options.guide)].row(s).transpose();
    return Eigen::Vector3d(axis + options.shift_ratio * (demo - axis));
  };
  std::optional<Eigen::Vector3d> first_waypoint;
  Eigen::Vector3d reproduce_from = p0;
  Eigen::Index start_section = 0;
  // Fig. 15, by geometry alone; what is done about it depends on the method.
  plan.start_case = inside ? StartCase::InsideCylinder
                    : off_plane <= options.coplanar_tolerance ? StartCase::Coplanar
                                                              : StartCase::Outside;
  const bool reencode = adapt && plan.start_case == StartCase::Outside;
  if (inside) {
    start_section = *inside;
  } else if (reencode) {
    // Fig. 15c: lines from the start to every demo start, re-encoded; section 0 is then the
    // vertex p0 and η is taken from a waypoint sampled on section 1.
    set = connect_start(set, start, connection_spacing(options, set));
    gc = GeneralizedCylinder::encode(set, options.cylinder);
    first_waypoint = options.guide >= 0 ? guided(gc, 1) : gc.sample(1, options.seed);
  } else if (adapt) {
    // Fig. 15b: connect the start to the boundary of section 0 in its direction.
    const Eigen::Vector2d local = gc.local(0, p0);
    reproduce_from = gc.boundary_point(0, std::atan2(local.y(), local.x()));
  }
  // GC/GCO outside the cylinder reproduce from p0's projection onto section 0 (η > 1), as the
  // paper's GC does; the start is connected to it below.
  if (options.guide >= 0 && !reencode) {
    // Fig. 17 at the start section: begin near the corrective demonstration.
    reproduce_from = guided(gc, start_section);
  }
  plan.times.encode_ms = elapsed_ms(t);

  // Reproduce (Eq. 3-5). A plan always begins exactly at the start: a line joins the start to
  // the first reproduced waypoint when they differ (a projection, a boundary point, a guide).
  t = Clock::now();
  Reproduction reproduction = reproduce(gc, reproduce_from, start_section, first_waypoint);
  // Row i of the reproduction lies on section start_section + i.
  const bool follow = options.guide >= 0 && options.follow_guide;
  if (follow) {
    for (Eigen::Index i = 0; i < reproduction.positions.rows(); ++i) {
      reproduction.positions.row(i) = guided(gc, reproduction.start_section + i).transpose();
    }
  }
  Eigen::VectorXd anchor;  // goal anchoring weights per reproduced row (empty: off)
  if (options.anchor_goal) {
    anchor = anchor_weights(gc, reproduction.start_section, options);
    anchor_positions(gc, reproduction.start_section, anchor, target.position,
                     options.critical.plane_normal, reproduction.positions);
  }
  plan.similarity_ratio = reproduction.similarity_ratio;
  plan.first_section = reproduction.start_section;
  Positions positions = reproduction.positions;
  const Eigen::Vector3d joint = positions.row(0).transpose();
  if ((joint - p0).norm() > 1e-9) {
    const Eigen::Index count =
        line_samples((joint - p0).norm(), connection_spacing(options, set), 1);
    Positions joined(count + positions.rows(), 3);
    joined.topRows(count) = line(p0, joint, count);
    joined.bottomRows(positions.rows()) = positions;
    positions = std::move(joined);
    plan.connection = count;
  }
  plan.times.reproduce_ms = elapsed_ms(t);

  // Orientation constraint (Fig. 13): critical orientations and the slerp profile.
  t = Clock::now();
  const Eigen::Index n = positions.rows();
  Quaternions orientations(n, 4);
  CriticalOptions critical_options = options.critical;
  // The seat the profile ends on (goal anchoring: the equivalent yaw nearest the demos'); the
  // adaptive keys are placed for that profile and left out of the anchored rows.
  const Eigen::Quaterniond seated =
      options.anchor_goal ? seat_orientation(gc, target.orientation,
                                             options.critical.plane_normal, options.seat_symmetry)
                          : target.orientation;
  critical_options.profile_start = start.orientation;
  critical_options.profile_final = seated;
  if (anchor.size() > 0) critical_options.anchored_from = first_anchored(anchor);
  if (options.insertion_before_plane) {
    const Eigen::Vector3d normal = options.critical.plane_normal.normalized();
    const Eigen::Index last = gc.sections() - 1;
    for (Eigen::Index s = 0; s <= last; ++s) {
      const Eigen::Vector3d a = gc.axis().row(s).transpose();
      if (normal.dot(a - options.critical.plane_point) >= 0) {
        const double end = static_cast<double>(s) / static_cast<double>(std::max<Eigen::Index>(last, 1));
        if (end > critical_options.window.begin) {
          critical_options.window.end = std::min(critical_options.window.end, end);
        }
        break;
      }
    }
  }
  if (oriented) {
    CriticalOrientations critical =
        critical_orientations(gc, critical_options, &reproduction.positions);
    if (follow) {
      const Quaternions& demo =
          gc.demonstrations().orientations[static_cast<std::size_t>(options.guide)];
      const Eigen::Index offset = reproduction.start_section;
      for (std::size_t j = 0; j < critical.indices.size(); ++j) {
        const Eigen::Index row = static_cast<Eigen::Index>(j);
        const Eigen::Quaterniond mean = quaternion_at(critical.orientations, row);
        const Eigen::Quaterniond toward = quaternion_at(demo, critical.indices[j] + offset);
        set_quaternion(critical.orientations, row, mean.slerp(options.shift_ratio, toward));
      }
    }
    plan.insertion = critical.insertion >= 0 ? critical.insertion + plan.connection : -1;
    for (auto& index : critical.indices) index += plan.connection;
    plan.critical_indices = critical.indices;
    orientations = orientation_profile(n, start.orientation, critical, seated);
    if (anchor.size() > 0) anchor_orientations(anchor, plan.connection, seated, orientations);
  } else {
    // Position-only methods need the insertion point only (reported, not imposed).
    const Eigen::Index s_hat = insertion_point(gc, critical_options.window);
    plan.insertion = s_hat >= reproduction.start_section
                         ? s_hat - reproduction.start_section + plan.connection
                         : -1;
    // Position-only IK ignores these; they keep the poses well formed.
    for (Eigen::Index i = 0; i < n; ++i) set_quaternion(orientations, i, start.orientation);
  }
  plan.times.orientation_ms = elapsed_ms(t);

  // The paper's validation of the cylinder itself (Fig. 14, step 3), before IK.
  if (options.validate) {
    t = Clock::now();
    plan.tube = scene_.check_cylinder(gc);
    plan.times.tube_ms = elapsed_ms(t);
    plan.times.validation_ms = plan.times.tube_ms;
  }

  // Inverse kinematics along the path.
  t = Clock::now();
  plan.poses.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    auto& pose = plan.poses[static_cast<std::size_t>(i)];
    pose.position = positions.row(i).transpose();
    pose.orientation = quaternion_at(orientations, i);
  }
  IkOptions ik = options.ik;
  ik.seed = options.seed;
  if (!oriented) ik.orientation_weight = 0.0;
  Eigen::VectorXd seed = seed_q;
  if (seed.size() == 0) {
    const IkResult at_start = check_start(start, options).ik;
    seed = at_start.ok() ? at_start.q : robot_.nominal_configuration();
  }
  PathIkResult path = robot_.inverse_kinematics_path(plan.poses, seed, ik);
  plan.joints = std::move(path.q);
  plan.ik_status = std::move(path.status);
  plan.first_ik_failure = path.first_failure;
  plan.times.ik_ms = elapsed_ms(t);

  // Validation (Fig. 14, step 3) in the FCL scene.
  if (plan.first_ik_failure >= 0) {
    plan.status = PlanStatus::IkFailed;
  } else if (options.validate) {
    t = Clock::now();
    // With the robot's links when the scene has them; the carried component alone otherwise.
    plan.collision = scene_.has_robot()
                         ? scene_.sweep_joints(plan.joints, options.continuous, false)
                         : scene_.sweep_poses(plan.poses, options.continuous, false);
    plan.times.validation_ms += elapsed_ms(t);
    plan.status = plan.collision.collision_free ? PlanStatus::Ok : PlanStatus::Collision;
  }
  plan.cylinder = std::move(gc);
  return plan;
}

}  // namespace gco
