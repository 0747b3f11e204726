#include <gco/planner.hpp>

#include "common.hpp"

#include <cstdint>

namespace gco::bindings {

namespace {

py::array_t<std::int64_t> indices_to_array(const std::vector<Eigen::Index>& indices) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(indices.size()));
  auto r = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < indices.size(); ++i) {
    r(static_cast<py::ssize_t>(i)) = static_cast<std::int64_t>(indices[i]);
  }
  return out;
}

// Sets a field on a copy and keeps it only if PlannerOptions::check() accepts the result: the
// ranges are defined once, in C++ (cpp/src/options.cpp).
template <typename Set>
void checked(PlannerOptions& o, Set&& set) {
  PlannerOptions c = o;
  set(c);
  c.check();  // std::invalid_argument reaches Python as ValueError
  o = c;
}

Method method_arg(const py::handle& value) {
  if (py::isinstance<Method>(value)) return value.cast<Method>();
  const std::string name = py::str(value);
  for (Method m : {Method::GC, Method::GCO, Method::GCT, Method::GCOT}) {
    if (name == to_string(m)) return m;
  }
  throw py::value_error("unknown method '" + name + "' (expected GC, GCO, GCT or GCOT)");
}

}  // namespace

void bind_planner(py::module_& m) {
  py::enum_<Method>(m, "Method", "Planning method of the paper's experiments.")
      .value("GC", Method::GC, "positions from the cylinder, position-only IK (baseline)")
      .value("GCO", Method::GCO, "GC with critical orientations")
      .value("GCT", Method::GCT, "GC with trajectory adaptation")
      .value("GCOT", Method::GCOT, "GCO with trajectory adaptation");
  py::enum_<StartCase>(m, "StartCase", "How the start relates to the cylinder (paper Fig. 15).")
      .value("InsideCylinder", StartCase::InsideCylinder)
      .value("Coplanar", StartCase::Coplanar)
      .value("Outside", StartCase::Outside);
  py::enum_<PlanStatus>(m, "PlanStatus", "Outcome of planning, before any execution.")
      .value("Ok", PlanStatus::Ok)
      .value("IkFailed", PlanStatus::IkFailed)
      .value("Collision", PlanStatus::Collision);

  py::class_<PlannerOptions>(m, "PlannerOptions", R"doc(
Options of Planner.plan. Every field is a keyword of the constructor.

method : Method or "GC" | "GCO" | "GCT" | "GCOT"
policy, k : critical-orientation policy (CriticalPolicy) and, for NearPlane, k of them (0 = all)
spread : how NearPlane chooses its k (Spread.Even or Spread.Adaptive)
plane_point, plane_normal : the installation plane (world frame)
component_half_diagonal : half the carried component's largest bounding-box diagonal (m)
insertion_window : (begin, end) fractions of the sections searched for the insertion point
minimum_radius : floor of the cross-section radius (m)
coplanar_tolerance : distance (m) under which a start counts as on section 0's plane
connection_spacing : spacing (m) of adaptation lines, 0 = the demos' mean spacing
validate, continuous : sweep the path through the scene, also between waypoints
seed : first waypoint sample (Outside case) and IK restarts
guide, shift_ratio : corrective demonstration index and ρ (paper Eq. 10, Fig. 17)
follow_guide : Eq. 10 at every section, positions and critical orientations (our extension)
ik_position_tolerance, ik_orientation_tolerance, ik_max_iterations, ik_restarts, max_joint_step
)doc")
      .def(py::init([](const py::kwargs& kwargs) {
        return options_from_kwargs<PlannerOptions>(kwargs, "PlannerOptions");
      }))
      .def_property(
          "method", [](const PlannerOptions& o) { return o.method; },
          [](PlannerOptions& o, const py::handle& v) { o.method = method_arg(v); })
      .def_property(
          "policy", [](const PlannerOptions& o) { return o.critical.policy; },
          [](PlannerOptions& o, CriticalPolicy v) { o.critical.policy = v; })
      .def_property(
          "spread", [](const PlannerOptions& o) { return o.critical.spread; },
          [](PlannerOptions& o, Spread v) { o.critical.spread = v; })
      .def_property(
          "k", [](const PlannerOptions& o) { return o.critical.k; },
          [](PlannerOptions& o, Eigen::Index v) { checked(o, [&](auto& c) { c.critical.k = v; }); })
      .def_property(
          "plane_point", [](const PlannerOptions& o) { return o.critical.plane_point; },
          [](PlannerOptions& o, const py::handle& v) {
            o.critical.plane_point = vector_arg(v, "plane_point", 3);
          })
      .def_property(
          "plane_normal", [](const PlannerOptions& o) { return o.critical.plane_normal; },
          [](PlannerOptions& o, const py::handle& v) {
            const Eigen::Vector3d n = vector_arg(v, "plane_normal", 3);
            checked(o, [&](auto& c) { c.critical.plane_normal = n; });
          })
      .def_property(
          "component_half_diagonal",
          [](const PlannerOptions& o) { return o.critical.component_half_diagonal; },
          [](PlannerOptions& o, double v) {
            checked(o, [&](auto& c) { c.critical.component_half_diagonal = v; });
          })
      .def_property(
          "insertion_window",
          [](const PlannerOptions& o) {
            return py::make_tuple(o.critical.window.begin, o.critical.window.end);
          },
          [](PlannerOptions& o, const std::pair<double, double>& w) {
            checked(o, [&](auto& c) { c.critical.window = {w.first, w.second}; });
          })
      .def_property(
          "minimum_radius", [](const PlannerOptions& o) { return o.cylinder.minimum_radius; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.cylinder.minimum_radius = v; }); })
      .def_readwrite("insertion_before_plane", &PlannerOptions::insertion_before_plane,
                     "search the insertion point only before the axis reaches the plane")
      .def_property(
          "coplanar_tolerance", [](const PlannerOptions& o) { return o.coplanar_tolerance; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.coplanar_tolerance = v; }); })
      .def_property(
          "connection_spacing", [](const PlannerOptions& o) { return o.connection_spacing; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.connection_spacing = v; }); })
      .def_property(
          "guide", [](const PlannerOptions& o) { return o.guide; },
          [](PlannerOptions& o, int v) { checked(o, [&](auto& c) { c.guide = v; }); },
          "index of the corrective demonstration (-1: none)")
      .def_property(
          "shift_ratio", [](const PlannerOptions& o) { return o.shift_ratio; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.shift_ratio = v; }); })
      .def_readwrite("follow_guide", &PlannerOptions::follow_guide,
                     "Eq. 10 at every section, for positions and critical orientations (our extension)")
      .def_readwrite("anchor_goal", &PlannerOptions::anchor_goal,
                     "goal anchoring: the plan ends on the target seat (our extension of Eq. 3-5)")
      .def_readwrite("anchor_length", &PlannerOptions::anchor_length,
                     "metres of axis over which eta fades to 0 before the seat")
      .def_readwrite("anchor_hold", &PlannerOptions::anchor_hold,
                     "metres at the end already on the anchored path")
      .def_readwrite("seat_symmetry", &PlannerOptions::seat_symmetry,
                     "equivalent yaws of the seated component (square tile 4, rectangle 2), 1..360")
      .def_readwrite("start_clearance", &PlannerOptions::start_clearance,
                     "m: a possible start keeps the carried component this far from the robot")
      .def_readwrite("validate", &PlannerOptions::validate)
      .def_readwrite("continuous", &PlannerOptions::continuous)
      .def_readwrite("seed", &PlannerOptions::seed)
      .def_property(
          "ik_position_tolerance", [](const PlannerOptions& o) { return o.ik.position_tolerance; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.ik.position_tolerance = v; }); })
      .def_property(
          "ik_orientation_tolerance",
          [](const PlannerOptions& o) { return o.ik.orientation_tolerance; },
          [](PlannerOptions& o, double v) {
            checked(o, [&](auto& c) { c.ik.orientation_tolerance = v; });
          })
      .def_property(
          "ik_max_iterations", [](const PlannerOptions& o) { return o.ik.max_iterations; },
          [](PlannerOptions& o, int v) { checked(o, [&](auto& c) { c.ik.max_iterations = v; }); })
      .def_property(
          "ik_restarts", [](const PlannerOptions& o) { return o.ik.restarts; },
          [](PlannerOptions& o, int v) { checked(o, [&](auto& c) { c.ik.restarts = v; }); })
      .def_property(
          "max_joint_step", [](const PlannerOptions& o) { return o.ik.max_joint_step; },
          [](PlannerOptions& o, double v) { checked(o, [&](auto& c) { c.ik.max_joint_step = v; }); });

  py::class_<StageTimes>(m, "StageTimes", "Milliseconds per planning stage.")
      .def_readonly("encode_ms", &StageTimes::encode_ms)
      .def_readonly("reproduce_ms", &StageTimes::reproduce_ms)
      .def_readonly("orientation_ms", &StageTimes::orientation_ms)
      .def_readonly("ik_ms", &StageTimes::ik_ms)
      .def_readonly("validation_ms", &StageTimes::validation_ms,
                    "the whole validation: tube check plus sweep")
      .def_readonly("tube_ms", &StageTimes::tube_ms, "the tube check (inside validation_ms)")
      .def_property_readonly("plan_ms", &StageTimes::plan_ms,
                             "encoding to IK, the paper's computation time")
      .def_property_readonly("total_ms", &StageTimes::total_ms, "plan_ms + validation_ms")
      .def("as_dict", [](const StageTimes& t) {
        py::dict d;
        d["encode_ms"] = t.encode_ms;
        d["reproduce_ms"] = t.reproduce_ms;
        d["orientation_ms"] = t.orientation_ms;
        d["ik_ms"] = t.ik_ms;
        d["validation_ms"] = t.validation_ms;
        d["tube_ms"] = t.tube_ms;
        d["plan_ms"] = t.plan_ms();
        return d;
      });

  py::class_<Plan>(m, "Plan", "A planned, validated trajectory (see Planner.plan).")
      .def_readonly("status", &Plan::status)
      .def_readonly("method", &Plan::method)
      .def_readonly("start_case", &Plan::start_case)
      .def_property_readonly("poses", [](const Plan& p) { return poses_to_array(p.poses); },
                             "(N, 7) tcp poses (x, y, z, qx, qy, qz, qw), world frame")
      .def_readonly("joints", &Plan::joints, "(N, dof) joint path")
      .def_property_readonly(
          "ik_status",
          [](const Plan& p) {
            py::list out;
            for (auto s : p.ik_status) out.append(py::cast(s));
            return out;
          },
          "IkStatus per waypoint")
      .def_readonly("first_ik_failure", &Plan::first_ik_failure)
      .def_readonly("insertion", &Plan::insertion, "waypoint index of the insertion point")
      .def_property_readonly(
          "critical_indices", [](const Plan& p) { return indices_to_array(p.critical_indices); },
          "waypoint indices constrained to a critical orientation")
      .def_readonly("similarity_ratio", &Plan::similarity_ratio, "η of the reproduction")
      .def_readonly("first_section", &Plan::first_section)
      .def_readonly("connection", &Plan::connection,
                    "waypoints of the connecting line before the cylinder part")
      .def_readonly("collision", &Plan::collision, "SweepReport of the validation")
      .def_readonly("tube", &Plan::tube,
                    "TubeReport: the cylinder against the obstacles, checked before IK")
      .def_readonly("times", &Plan::times)
      .def_readonly("cylinder", &Plan::cylinder, "the (adapted) GeneralizedCylinder used")
      .def("__repr__", [](const Plan& p) {
        return std::string("<gco.Plan ") + to_string(p.method) + " " + to_string(p.status) +
               ", " + std::to_string(p.poses.size()) + " waypoints, start " +
               to_string(p.start_case) + ">";
      });

  py::class_<StartCheck>(m, "StartCheck", "A start pose's configuration and its robot contacts.")
      .def_readonly("ik", &StartCheck::ik)
      .def_property_readonly(
          "robot_contact",
          [](const StartCheck& c) { return c.robot_contact ? py::cast(*c.robot_contact) : py::none(); },
          "Collision of kind 'robot' or 'self' at the start, or None")
      .def_property_readonly("possible", &StartCheck::possible)
      .def("__bool__", &StartCheck::possible)
      .def("__repr__", [](const StartCheck& c) {
        return std::string("<gco.StartCheck ") +
               (c.possible() ? "possible"
                : !c.ik.ok() ? std::string("IK ") + to_string(c.ik.status)
                             : c.robot_contact->body + " inside " + c.robot_contact->obstacle) +
               ">";
      });

  py::class_<Planner>(m, "Planner", R"doc(
The GCO planner for one robot in one scene (paper Figs. 9, 13, 14, 16).

Parameters
----------
robot : Robot (its base pose set: poses are in the world frame)
scene : Scene (the FCL scene the plan is validated in)
)doc")
      .def(py::init<Robot, Scene>(), py::arg("robot"), py::arg("scene"))
      // Copies: changing them must not change (or race with) the planner's own.
      .def_property_readonly("robot", [](const Planner& p) { return p.robot(); },
                             "a copy of the planner's robot")
      .def_property_readonly("scene", [](const Planner& p) { return p.scene(); },
                             "a copy of the planner's FCL scene")
      .def(
          "plan",
          [](const Planner& self, const AlignedSet& demos, const py::handle& start,
             const py::handle& target, const PlannerOptions& options, const py::handle& seed_q) {
            const Pose s = pose_arg(start, "start");
            const Pose g = pose_arg(target, "target");
            Eigen::VectorXd seed;
            if (!seed_q.is_none()) seed = vector_arg(seed_q, "seed_q", self.robot().dof());
            py::gil_scoped_release release;
            return self.plan(demos, s, g, options, seed);
          },
          py::arg("demonstrations"), py::arg("start"), py::arg("target"),
          py::arg_v("options", PlannerOptions(), "PlannerOptions()"),
          py::arg("seed_q") = py::none(),
          R"doc(
Plan from a start tool pose (7,) to a target tool pose (7,).

GC/GCO reproduce inside the demonstrations' own cylinder; GCT/GCOT translate the demonstrations
to the target and adapt to the start (inside / coplanar / outside). Returns a Plan; raises
ValueError on bad input. Releases the GIL.
)doc")
      .def(
          "check_start",
          [](const Planner& self, const py::handle& start, const PlannerOptions& options,
             const py::handle& seed_q) {
            const Pose s = pose_arg(start, "start");
            Eigen::VectorXd seed;
            if (!seed_q.is_none()) seed = vector_arg(seed_q, "seed_q", self.robot().dof());
            py::gil_scoped_release release;
            return self.check_start(s, options, seed);
          },
          py::arg("start"), py::arg_v("options", PlannerOptions(), "PlannerOptions()"),
          py::arg("seed_q") = py::none(),
          R"doc(
Where the robot stands at a start tool pose (7,), as plan() starts from it, and whether that is
physically possible: the full-pose IK (``ik``) and any contact of the carried component with the
robot or of the robot with itself there (``robot_contact``, a Collision or None).

Returns
-------
StartCheck (``possible`` is True when IK converged and nothing is inside the robot)
)doc")
      .def(
          "plan_from_joints",
          [](const Planner& self, const AlignedSet& demos, const py::handle& start_q,
             const py::handle& target, const PlannerOptions& options) {
            const Eigen::VectorXd q = vector_arg(start_q, "start_q", self.robot().dof());
            const Pose g = pose_arg(target, "target");
            py::gil_scoped_release release;
            return self.plan_from_joints(demos, q, g, options);
          },
          py::arg("demonstrations"), py::arg("start_q"), py::arg("target"),
          py::arg_v("options", PlannerOptions(), "PlannerOptions()"),
          "Plan from a joint configuration (its FK is the start; it seeds the IK).");

  m.def(
      "translate_to_target",
      [](const AlignedSet& demos, const py::handle& target) {
        return translate_to_target(demos, vector_arg(target, "target", 3));
      },
      py::arg("demonstrations"), py::arg("target"),
      "Every demonstration translated so that its last position is `target` (3,).");
  m.def(
      "connect_start",
      [](const AlignedSet& demos, const py::handle& start, double spacing) {
        return connect_start(demos, pose_arg(start, "start"), spacing);
      },
      py::arg("demonstrations"), py::arg("start"), py::arg("spacing"),
      "Straight lines from the start pose (7,) to every demonstration's first sample, prepended.");
}

}  // namespace gco::bindings
