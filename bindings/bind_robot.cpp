// gco.Robot: kinematics of a URDF arm. Poses cross the boundary as 7 numbers
// (x, y, z, qx, qy, qz, qw); joint vectors as (dof,) and batches as (N, dof) arrays.
#include "common.hpp"

#include <gco/robot.hpp>

#include <optional>

namespace gco::bindings {

namespace {

Eigen::VectorXd joints_arg(const Robot& r, const py::handle& obj, const std::string& name) {
  return vector_arg(obj, name, r.dof());
}

Eigen::VectorXd seed_arg(const Robot& r, const py::handle& obj) {
  if (obj.is_none()) return r.nominal_configuration();
  return joints_arg(r, obj, "seed");
}

// The flat keywords of 0.1 (deprecated): each sets the IkOptions field of its name.
constexpr const char* kFlatIkKeywords[] = {"position_tolerance", "orientation_tolerance",
                                           "max_iterations", "restarts", "orientation_weight",
                                           "max_joint_step", "rng_seed"};

IkOptions options_arg(const std::optional<IkOptions>& options, const py::kwargs& flat,
                      const char* function) {
  IkOptions o = options.value_or(IkOptions{});
  if (flat.empty()) return o;
  py::object self = py::cast(o);
  for (const auto& item : flat) {
    const std::string key = py::str(item.first);
    bool known = false;
    for (const char* k : kFlatIkKeywords) known = known || key == k;
    if (!known) {
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                           key + "'");
    }
    self.attr(key.c_str()) = item.second;
  }
  if (PyErr_WarnEx(PyExc_DeprecationWarning,
                   (std::string(function) + ": flat IK keywords are deprecated, pass "
                    "options=gco.IkOptions(...)").c_str(),
                   1) < 0) {
    throw py::error_already_set();
  }
  return self.cast<IkOptions>();
}

const char* kind_name(LinkShape::Kind k) {
  switch (k) {
    case LinkShape::Kind::Box: return "box";
    case LinkShape::Kind::Cylinder: return "cylinder";
    case LinkShape::Kind::Sphere: return "sphere";
  }
  return "unknown";
}

constexpr const char* kIkOptionsDoc = R"doc(options : gco.IkOptions, optional (default IkOptions())
**flat : deprecated aliases of the IkOptions fields (position_tolerance, ..., rng_seed)
)doc";

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<IkOptions>(m, "IkOptions", R"doc(
Options of Robot.inverse_kinematics and inverse_kinematics_path. Every field is a keyword of the
constructor; the defaults are the C++ struct's (gco/robot.hpp), repr(IkOptions()) shows them.
)doc")
      .def(py::init([](const py::kwargs& kwargs) {
        return options_from_kwargs<IkOptions>(kwargs, "IkOptions");
      }))
      .def_readwrite("position_tolerance", &IkOptions::position_tolerance,
                     "m, |p_target - p(q)|")
      .def_readwrite("orientation_tolerance", &IkOptions::orientation_tolerance,
                     "rad, angle of R_target R(q)^T")
      .def_readwrite("max_iterations", &IkOptions::max_iterations,
                     "per attempt (the warm start and each restart)")
      .def_readwrite("restarts", &IkOptions::restarts,
                     "random restarts within limits after the warm start fails")
      .def_readwrite("orientation_weight", &IkOptions::orientation_weight,
                     "weight of the orientation rows; 0 = position-only (the paper's GC)")
      .def_readwrite("max_joint_step", &IkOptions::max_joint_step,
                     "rad, path mode: larger joint steps are reported Discontinuity")
      .def_readwrite("rng_seed", &IkOptions::seed,
                     "seeds the random restarts: results are reproducible")
      .def("__repr__", [](const IkOptions& o) {
        return "IkOptions(position_tolerance=" + py::repr(py::float_(o.position_tolerance)).cast<std::string>() +
               ", orientation_tolerance=" + py::repr(py::float_(o.orientation_tolerance)).cast<std::string>() +
               ", max_iterations=" + std::to_string(o.max_iterations) +
               ", restarts=" + std::to_string(o.restarts) +
               ", orientation_weight=" + py::repr(py::float_(o.orientation_weight)).cast<std::string>() +
               ", max_joint_step=" + py::repr(py::float_(o.max_joint_step)).cast<std::string>() +
               ", rng_seed=" + std::to_string(o.seed) + ")";
      });

  // Docstrings built once; pybind11 keeps the pointers.
  static const std::string ik_doc = std::string(R"doc(
Joint values reaching the tool pose `target`, from `seed` (default: nominal_configuration()).

Parameters
----------
target : (7,) pose (x, y, z, qx, qy, qz, qw), unit quaternion
seed : (dof,) warm start, clamped into the limits
)doc") + kIkOptionsDoc + R"doc(

Returns
-------
IkResult; check result.ok() or result.status, never a silent wrong answer.
)doc";
  static const std::string path_doc = std::string(R"doc(
IK along a path: waypoint i is seeded from the solution of waypoint i-1 (the first from `seed`).

Parameters
----------
waypoints : (N, 7) poses
seed : (dof,) joint values for the first waypoint (default: nominal_configuration())
)doc") + kIkOptionsDoc + R"doc(

Returns
-------
PathIkResult with q (N, dof), status per waypoint, residuals, first_failure, max_joint_step.
)doc";

  py::enum_<IkStatus>(m, "IkStatus", "Outcome of an inverse-kinematics solve; only Converged is usable.")
      .value("Converged", IkStatus::Converged, "within both tolerances and within limits")
      .value("MaxIterations", IkStatus::MaxIterations, "iterations and restarts used up")
      .value("JointLimits", IkStatus::JointLimits, "not converged; best attempt pinned at a limit")
      .value("Unreachable", IkStatus::Unreachable, "target beyond the arm's reach")
      .value("Discontinuity", IkStatus::Discontinuity,
             "path mode: converged but a joint jumped more than max_joint_step")
      .value("SolverError", IkStatus::SolverError, "KDL returned an error code");

  py::class_<IkResult>(m, "IkResult", "Result of one IK solve.")
      .def_readonly("q", &IkResult::q, "(dof,) joint values, always within limits")
      .def_readonly("status", &IkResult::status, "IkStatus")
      .def_readonly("position_error", &IkResult::position_error, "m")
      .def_readonly("orientation_error", &IkResult::orientation_error, "rad")
      .def_readonly("iterations", &IkResult::iterations, "over all attempts")
      .def("ok", &IkResult::ok, "True when status is Converged.")
      .def("__bool__", &IkResult::ok)
      .def("__repr__", [](const IkResult& r) {
        return std::string("<gco.IkResult ") + to_string(r.status) +
               " position_error=" + std::to_string(r.position_error) +
               " orientation_error=" + std::to_string(r.orientation_error) + ">";
      });

  py::class_<PathIkResult>(m, "PathIkResult", "Result of a path IK solve, one row per waypoint.")
      .def_readonly("q", &PathIkResult::q, "(N, dof) joint values")
      .def_readonly("status", &PathIkResult::status, "list of IkStatus, per waypoint")
      .def_property_readonly(
          "converged",
          [](const PathIkResult& r) {
            py::array_t<bool> out(static_cast<py::ssize_t>(r.status.size()));
            auto v = out.mutable_unchecked<1>();
            for (std::size_t i = 0; i < r.status.size(); ++i)
              v(static_cast<py::ssize_t>(i)) = r.status[i] == IkStatus::Converged;
            return out;
          },
          "(N,) bool, status == Converged")
      .def_readonly("position_error", &PathIkResult::position_error, "(N,) m")
      .def_readonly("orientation_error", &PathIkResult::orientation_error, "(N,) rad")
      .def_readonly("first_failure", &PathIkResult::first_failure,
                    "index of the first waypoint not Converged, -1 if none")
      .def_readonly("max_joint_step", &PathIkResult::max_joint_step,
                    "largest |dq_j| between consecutive waypoints, rad")
      .def("ok", &PathIkResult::ok, "True when every waypoint converged without a jump.")
      .def("__bool__", &PathIkResult::ok)
      .def("__len__", [](const PathIkResult& r) { return r.status.size(); })
      .def("__repr__", [](const PathIkResult& r) {
        return "<gco.PathIkResult " + std::to_string(r.status.size()) + " waypoints, first_failure=" +
               std::to_string(r.first_failure) + ", max_joint_step=" +
               std::to_string(r.max_joint_step) + ">";
      });

  py::class_<Robot>(m, "Robot", R"doc(
A serial arm read from a URDF (urdfdom), kinematics by KDL, IK by damped least squares.

Poses are 7 numbers (x, y, z, qx, qy, qz, qw) in the WORLD frame: world_T_tool =
base_pose * base_T_tool(q). Copies (copy.copy) share the model and have their own base pose.
)doc")
      .def_static("from_urdf_file", &Robot::from_urdf_file, py::arg("path"),
                  py::arg("base_link") = "base_link", py::arg("tip_link") = "tcp", R"doc(
Load the chain base_link → tip_link from a URDF file.

Raises
------
ValueError
    missing file, malformed URDF, unknown link, tip not below base, no movable joints.
)doc")
      .def_static("from_urdf_string", &Robot::from_urdf_string, py::arg("xml"),
                  py::arg("base_link") = "base_link", py::arg("tip_link") = "tcp",
                  "Load the chain base_link → tip_link from URDF text (errors as from_urdf_file).")
      .def("__copy__", [](const Robot& r) { return Robot(r); })
      .def("__deepcopy__", [](const Robot& r, const py::dict&) { return Robot(r); }, py::arg("memo"))
      .def_property_readonly("dof", &Robot::dof, "number of movable joints")
      .def_property_readonly("name", &Robot::name, "URDF robot name")
      .def_property_readonly("base_link", &Robot::base_link, "chain base link")
      .def_property_readonly("tip_link", &Robot::tip_link, "chain tip link (the tool frame)")
      .def_property_readonly("joint_names", &Robot::joint_names, "movable joints, base to tip")
      .def_property_readonly("lower_limits", &Robot::lower_limits, "(dof,) rad (m if prismatic)")
      .def_property_readonly("upper_limits", &Robot::upper_limits, "(dof,) rad (m if prismatic)")
      .def_property_readonly("velocity_limits", &Robot::velocity_limits, "(dof,) rad/s")
      .def_property_readonly("reach", &Robot::reach,
                             "largest distance from the first joint the tip can reach, m")
      .def("nominal_configuration", &Robot::nominal_configuration, R"doc(
The default IK seed, (dof,): the middle of each joint's limits (0 for continuous joints).
)doc")
      .def_property(
          "base_pose", [](const Robot& r) { return pose_to_array(r.base_pose()); },
          [](Robot& r, const py::handle& pose) { r.set_base_pose(pose_arg(pose, "base_pose")); },
          "world pose of the base link, 7 numbers (x, y, z, qx, qy, qz, qw)")
      .def(
          "forward_kinematics",
          [](const Robot& r, const py::handle& q) -> py::array_t<double> {
            const py::array a = py::array::ensure(q);
            if (a && a.ndim() == 2) {
              const Eigen::MatrixXd batch = matrix_arg(q, "q", r.dof());
              std::vector<Pose> poses;
              {
                py::gil_scoped_release release;
                poses = r.forward_kinematics(batch);
              }
              return poses_to_array(poses);
            }
            const Eigen::VectorXd v = joints_arg(r, q, "q");
            return pose_to_array(r.forward_kinematics(v));
          },
          py::arg("q"), R"doc(
Tool pose(s) for joint values.

Parameters
----------
q : (dof,) or (N, dof) array

Returns
-------
(7,) or (N, 7) array of poses (x, y, z, qx, qy, qz, qw)
)doc")
      .def(
          "jacobian",
          [](const Robot& r, const py::handle& q) {
            return r.jacobian(joints_arg(r, q, "q"));
          },
          py::arg("q"), R"doc(
The geometric Jacobian of the tool tip at q in the world frame, (6, dof): rows 0-2 the tip's
linear velocity (m/s), rows 3-5 its angular velocity (rad/s), per unit joint rate.
)doc")
      .def(
          "manipulability",
          [](const Robot& r, const py::handle& q, double length) {
            return r.manipulability(joints_arg(r, q, "q"), length);
          },
          py::arg("q"), py::arg("length") = 1.0, R"doc(
Yoshikawa's manipulability sqrt(det(J J^T)) of jacobian(q), its linear rows divided by
`length` (m): with the arm's size (e.g. reach) it has no unit, so one threshold serves any
arm. 0 at a singularity. ValueError for a length that is not finite and > 0.
)doc")
      .def(
          "inverse_kinematics",
          [](const Robot& r, const py::handle& target, const py::handle& seed,
             const std::optional<IkOptions>& options, const py::kwargs& flat) {
            const Pose t = pose_arg(target, "target");
            const Eigen::VectorXd s = seed_arg(r, seed);
            const IkOptions o = options_arg(options, flat, "inverse_kinematics");
            py::gil_scoped_release release;
            return r.inverse_kinematics(t, s, o);
          },
          py::arg("target"), py::arg("seed") = py::none(), py::kw_only(),
          py::arg("options") = py::none(),
          ik_doc.c_str())
      .def(
          "inverse_kinematics_path",
          [](const Robot& r, const py::handle& waypoints, const py::handle& seed,
             const std::optional<IkOptions>& options, const py::kwargs& flat) {
            const std::vector<Pose> w = poses_arg(waypoints, "waypoints");
            const Eigen::VectorXd s = seed_arg(r, seed);
            const IkOptions o = options_arg(options, flat, "inverse_kinematics_path");
            py::gil_scoped_release release;
            return r.inverse_kinematics_path(w, s, o);
          },
          py::arg("waypoints"), py::arg("seed") = py::none(), py::kw_only(),
          py::arg("options") = py::none(),
          path_doc.c_str())
      .def(
          "collision_shapes",
          [](const Robot& r) {
            py::list out;
            for (const auto& s : r.collision_shapes()) {
              py::dict d;
              d["link"] = s.link;
              d["kind"] = kind_name(s.kind);
              d["size"] = Eigen::Vector3d(s.size);
              d["origin"] = pose_to_array(s.origin);
              out.append(d);
            }
            return out;
          },
          R"doc(
Collision primitives of the chain's links (and links fixed to them, e.g. a tool).

Returns
-------
list of dict with keys link (str), kind ("box", "cylinder", "sphere"), size ((3,): box edge
lengths; cylinder (radius, length, 0) along local z; sphere (radius, 0, 0)) and origin ((7,) pose
of the primitive in the link frame).
)doc")
      .def("collision_link_joints", &Robot::collision_link_joints,
           "Movable joints between base_link and each collision link; links whose counts differ "
           "by at most one are not checked against each other for self-collision.")
      .def("collision_links", &Robot::collision_links,
           "Distinct link names of collision_shapes(), base to tip.")
      .def(
          "link_poses",
          [](const Robot& r, const py::handle& q) {
            const Eigen::VectorXd v = joints_arg(r, q, "q");
            return poses_to_array(r.link_poses(v));
          },
          py::arg("q"), "(L, 7) world poses of collision_links() at joint values q (dof,).")
      .def("__repr__", [](const Robot& r) {
        return "<gco.Robot " + r.name() + " " + r.base_link() + "->" + r.tip_link() + ", " +
               std::to_string(r.dof()) + " dof>";
      });

  // Both timings take the same arguments, checked the same way.
  const auto timing = [](auto fn) {
    return [fn](const py::handle& q, const py::handle& velocity_limits,
                const py::handle& acceleration_limits, double velocity_scale) {
      const Eigen::MatrixXd path = matrix_arg(q, "q", -1);
      const Eigen::VectorXd v = vector_arg(velocity_limits, "velocity_limits", path.cols());
      const Eigen::VectorXd a = vector_arg(acceleration_limits, "acceleration_limits", path.cols());
      py::gil_scoped_release release;
      return fn(path, v, a, velocity_scale);
    };
  };
  m.def(
      "check_rates",
      [](const py::handle& time, const py::handle& positions, const py::handle& velocities,
         const py::handle& accelerations, const py::handle& velocity_limits,
         const py::handle& acceleration_limits, double tolerance) -> py::object {
        const Eigen::VectorXd t = vector_arg(time, "time");
        const Eigen::MatrixXd q = matrix_arg(positions, "positions", -1);
        const Eigen::MatrixXd v = matrix_arg(velocities, "velocities", q.cols());
        const Eigen::MatrixXd a = matrix_arg(accelerations, "accelerations", q.cols());
        const Eigen::VectorXd vl = vector_arg(velocity_limits, "velocity_limits", q.cols());
        const Eigen::VectorXd al = vector_arg(acceleration_limits, "acceleration_limits", q.cols());
        RateCheck r;
        {
          py::gil_scoped_release release;
          r = check_rates(t, q, v, a, vl, al, tolerance);
        }
        if (r.kind == RateCheck::Kind::Ok) return py::none();
        static const char* names[] = {"ok", "segment velocity", "velocity", "acceleration",
                                      "velocity limit", "acceleration limit"};
        return py::make_tuple(names[static_cast<int>(r.kind)], r.sample, r.joint, r.got, r.want);
      },
      py::arg("time"), py::arg("positions"), py::arg("velocities"), py::arg("accelerations"),
      py::arg("velocity_limits"), py::arg("acceleration_limits"), py::arg("tolerance"), R"doc(
The first place where recorded rates depart from timed_trajectory's rule (at rest at both ends,
inside the time-weighted mean of the two segments' velocities and their change over the half
segments) by more than ``tolerance`` x the limit, or pass the limits x (1 + tolerance): None,
or (kind, sample, joint, got, want) with kind one of "segment velocity", "velocity",
"acceleration", "velocity limit", "acceleration limit".

Raises
------
ValueError
    Sizes that do not agree, fewer than 2 samples, time that does not strictly increase.
)doc");
  m.def(
      "fixed_transform",
      [](const std::string& urdf_path, const std::string& from_link, const std::string& to_link) {
        return pose_to_array(fixed_transform_from_urdf_file(urdf_path, from_link, to_link));
      },
      py::arg("urdf_path"), py::arg("from_link"), py::arg("to_link"), R"doc(
The pose (x, y, z, qx, qy, qz, qw) of link ``to_link`` in the frame of ``from_link`` when every
joint between them in the URDF's tree is fixed (``tool0`` to ``tcp``): what converts a pose
recorded in one frame of the tool into another.

Raises
------
ValueError
    A missing or malformed URDF, an unknown link, or a chain that passes a movable joint (the
    message names it and its links).
)doc");
  m.def(
      "time_parameterize", timing(&time_parameterize),
      py::arg("q"), py::arg("velocity_limits"), py::arg("acceleration_limits"),
      py::arg("velocity_scale") = 1.0, R"doc(
Times for a joint path so no joint exceeds its velocity or acceleration limit.

Constant joint velocity between waypoints, starting and ending at rest; velocity_scale in (0, 1]
slows the motion uniformly (velocities x s, accelerations x s^2).

Parameters
----------
q : (N, dof) joint path, 1 <= N <= 10^6, dof >= 1
velocity_limits, acceleration_limits : (dof,) positive
velocity_scale : float in (0, 1]

Returns
-------
(N,) times in seconds, t[0] = 0, non-decreasing
)doc");

  py::class_<Trajectory>(m, "Trajectory", "A timed joint trajectory (time, positions, velocities, "
                                          "accelerations), as a controller is sent it.")
      .def_readonly("time", &Trajectory::time, "(N,) s from the start")
      .def_readonly("positions", &Trajectory::positions, "(N, dof) rad")
      .def_readonly("velocities", &Trajectory::velocities, "(N, dof) rad/s, zero at both ends")
      .def_readonly("accelerations", &Trajectory::accelerations, "(N, dof) rad/s^2");
  m.def(
      "timed_trajectory", timing(&timed_trajectory),
      py::arg("q"), py::arg("velocity_limits"), py::arg("acceleration_limits"),
      py::arg("velocity_scale") = 1.0, R"doc(
time_parameterize with the velocity and acceleration at every waypoint (gco.Trajectory).

The velocity at a waypoint is the time-weighted mean of its two segments' velocities (zero at
both ends), the acceleration their difference over the half segments around it: within
velocity_limits and acceleration_limits (x velocity_scale, x velocity_scale^2).
)doc");
}

}  // namespace gco::bindings
