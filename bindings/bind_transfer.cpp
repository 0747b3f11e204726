// gco.plan_transfer: OMPL transfer motions validated by the FCL scene.
#include "common.hpp"

#include <gco/robot.hpp>
#include <gco/transfer.hpp>

#include <optional>

namespace gco::bindings {

namespace {

// A field set on a copy that TransferOptions::check() must accept: the ranges live in C++.
template <typename T>
auto checked_field(T TransferOptions::*field) {
  return [field](TransferOptions& o, T v) {
    TransferOptions c = o;
    c.*field = v;
    c.check();
    o = c;
  };
}

}  // namespace

void bind_transfer(py::module_& m) {
  py::class_<TransferOptions>(m, "TransferOptions", R"doc(
Options of plan_transfer (angles in rad, times in s); each set value is range-checked.

Attributes
----------
max_planning_time : float
    Bound on RRT-Connect's search, (0, 600] s (planning stops at the first path).
check_resolution : float
    Longest joint-space step OMPL's motion checker takes unchecked, (0, 1] rad.
range : float
    RRT-Connect's extension step, rad; 0: OMPL's default.
waypoint_spacing : float
    Largest joint step between waypoints of the returned path, (0, 1] rad.
seed : int
    Seeds the state sampler and the simplifier.
attempts : int
    Plans tried when the continuous sweep finds a contact between checked states, [1, 16];
    each retry halves check_resolution and takes the next seed.
)doc")
      .def(py::init([](const py::kwargs& kwargs) {
             return options_from_kwargs<TransferOptions>(kwargs, "TransferOptions");
           }))
      .def_property("max_planning_time", [](const TransferOptions& o) { return o.max_planning_time; },
                    checked_field(&TransferOptions::max_planning_time))
      .def_property("check_resolution", [](const TransferOptions& o) { return o.check_resolution; },
                    checked_field(&TransferOptions::check_resolution))
      .def_property("range", [](const TransferOptions& o) { return o.range; },
                    checked_field(&TransferOptions::range))
      .def_property("waypoint_spacing", [](const TransferOptions& o) { return o.waypoint_spacing; },
                    checked_field(&TransferOptions::waypoint_spacing))
      .def_property("seed", [](const TransferOptions& o) { return o.seed; },
                    checked_field(&TransferOptions::seed))
      .def_property("attempts", [](const TransferOptions& o) { return o.attempts; },
                    checked_field(&TransferOptions::attempts));

  py::enum_<TransferStatus>(m, "TransferStatus", "Outcome of plan_transfer.")
      .value("Ok", TransferStatus::Ok, "found, simplified and proven by the continuous sweep")
      .value("StartInCollision", TransferStatus::StartInCollision, "the start is not valid")
      .value("GoalInCollision", TransferStatus::GoalInCollision, "the goal is not valid")
      .value("NoPath", TransferStatus::NoPath, "no path within max_planning_time")
      .value("SweepCollision", TransferStatus::SweepCollision,
             "every attempt met something between OMPL's checked states");

  py::class_<TransferResult>(m, "TransferResult", R"doc(
A planned transfer.

Attributes
----------
status : TransferStatus
path : (N, dof) array
    The joint path from the start to the goal (empty unless status is Ok).
planning_ms, simplify_ms, validation_ms : float
    RRT-Connect, OMPL's simplifier and the continuous sweeps, over all attempts.
attempts, planned_states, simplified_states : int
collision : Collision
    What the start, the goal or the last sweep met (status is not Ok).
sweep : SweepReport
    The final continuous sweep.
)doc")
      .def_readonly("status", &TransferResult::status)
      .def_property_readonly("path", [](const TransferResult& r) { return RowMatrix(r.path); })
      .def_readonly("planning_ms", &TransferResult::planning_ms)
      .def_readonly("simplify_ms", &TransferResult::simplify_ms)
      .def_readonly("validation_ms", &TransferResult::validation_ms)
      .def_readonly("attempts", &TransferResult::attempts)
      .def_readonly("planned_states", &TransferResult::planned_states)
      .def_readonly("simplified_states", &TransferResult::simplified_states)
      .def_readonly("collision", &TransferResult::collision)
      .def_readonly("sweep", &TransferResult::sweep)
      .def("ok", [](const TransferResult& r) { return r.status == TransferStatus::Ok; });

  m.def(
      "plan_transfer",
      [](const Scene& scene, const Robot& robot, const py::handle& from, const py::handle& to,
         const std::optional<TransferOptions>& options) {
        const Eigen::VectorXd a = vector_arg(from, "from_q"), b = vector_arg(to, "to_q");
        const TransferOptions o = options.value_or(TransferOptions{});
        py::gil_scoped_release release;  // planning and sweeping take tens of ms
        return plan_transfer(scene, robot, a, b, o);
      },
      py::arg("scene"), py::arg("robot"), py::arg("from_q"), py::arg("to_q"),
      py::arg("options") = py::none(), R"doc(
A collision-free joint path from ``from_q`` to ``to_q``: OMPL's RRT-Connect in the robot's joint
box with ``scene`` as validity checker (its robot, carried component and obstacles), shortened by
OMPL's simplifier, interpolated to ``options.waypoint_spacing`` and proven by the scene's
continuous joint sweep. Reproducible from ``options.seed``.

Raises
------
ValueError
    Sizes other than the robot's dof, non-finite values, joints outside the limits.
RuntimeError
    A scene without a robot.
)doc");
}

}  // namespace gco::bindings
