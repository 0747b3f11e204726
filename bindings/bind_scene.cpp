// gco.Scene: the FCL collision scene the planner validates with.
#include "common.hpp"

#include <gco/robot.hpp>
#include <gco/scene.hpp>

namespace gco::bindings {

namespace {

py::object optional_collision(const std::optional<Collision>& c) {
  if (!c) return py::none();
  return py::cast(*c);
}

Eigen::VectorXd q_arg(const py::handle& q) { return vector_arg(q, "q"); }

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Collision>(m, "Collision", R"doc(
What collided, and where along a path.

Attributes
----------
waypoint : int
    The waypoint, or the start of the segment (waypoint → waypoint + 1) that collides.
fraction : float
    0 at the waypoint itself; in (0, 1) for a contact between it and the next waypoint.
body : str
    The carried component's name ("tile" when unnamed) or a robot link name.
obstacle : str
    The obstacle's name, or the robot link that ``body`` is inside (kind "robot" or "self").
kind : str
    "obstacle" (a world box), "robot" (the carried component inside a robot link) or "self"
    (a robot link inside another, non-adjacent one).
)doc")
      .def_property_readonly("kind", [](const Collision& c) { return std::string(to_string(c.kind)); })
      .def_readonly("waypoint", &Collision::waypoint)
      .def_readonly("fraction", &Collision::fraction)
      .def_readonly("body", &Collision::body)
      .def_readonly("obstacle", &Collision::obstacle)
      .def("__repr__", [](const Collision& c) {
        return "<gco.Collision " + c.body + " hit " + c.obstacle + " (" + to_string(c.kind) +
               ") at waypoint " +
               std::to_string(c.waypoint) +
               (c.fraction > 0 ? " + " + std::to_string(c.fraction) : std::string()) + ">";
      });

  py::class_<SweepReport>(m, "SweepReport", R"doc(
The result of checking a whole path.

Attributes
----------
collision_free : bool
first : Collision or None
    The earliest collision along the path.
colliding_waypoints : (K,) int64 array
    Sorted waypoints whose pose collides or (continuous sweeps) whose motion to the next does.
min_distance : float
    Smallest signed distance over the waypoints between any body and any obstacle (m, real
    shapes; negative = penetration depth); inf with no obstacles; nan when the sweep was
    called with measure_distance=False.
)doc")
      .def_readonly("collision_free", &SweepReport::collision_free)
      .def_property_readonly("first",
                             [](const SweepReport& r) {
                               return r.collision_free ? py::none() : py::cast(r.first);
                             })
      .def_property_readonly("colliding_waypoints",
                             [](const SweepReport& r) {
                               py::array_t<std::int64_t> a(
                                   static_cast<py::ssize_t>(r.colliding_waypoints.size()));
                               for (std::size_t i = 0; i < r.colliding_waypoints.size(); ++i) {
                                 a.mutable_at(static_cast<py::ssize_t>(i)) =
                                     static_cast<std::int64_t>(r.colliding_waypoints[i]);
                               }
                               return a;
                             })
      .def_readonly("min_distance", &SweepReport::min_distance)
      .def("__bool__", [](const SweepReport& r) { return r.collision_free; },
           "True when the path is collision free.")
      .def("__repr__", [](const SweepReport& r) {
        if (r.collision_free) return std::string("<gco.SweepReport collision free>");
        return "<gco.SweepReport " + std::to_string(r.colliding_waypoints.size()) +
               " colliding waypoints, first: " + r.first.body + " hit " + r.first.obstacle +
               " at waypoint " + std::to_string(r.first.waypoint) + ">";
      });

  py::class_<TubeCollision>(m, "TubeCollision", "A slab of the cylinder that meets an obstacle.")
      .def_readonly("section", &TubeCollision::section, "the slab from this section to the next")
      .def_readonly("obstacle", &TubeCollision::obstacle)
      .def("__repr__", [](const TubeCollision& c) {
        return "<gco.TubeCollision section " + std::to_string(c.section) + " meets " + c.obstacle + ">";
      });

  py::class_<TubeReport>(m, "TubeReport", R"doc(
The tube check: the generalized cylinder's slabs against the obstacles.

Attributes
----------
collision_free : bool
collisions : list of TubeCollision
    Every (slab, obstacle) that meets, by section.
)doc")
      .def_readonly("collision_free", &TubeReport::collision_free)
      .def_readonly("collisions", &TubeReport::collisions)
      .def("__bool__", [](const TubeReport& r) { return r.collision_free; })
      .def("__repr__", [](const TubeReport& r) {
        if (r.collision_free) return std::string("<gco.TubeReport collision free>");
        return "<gco.TubeReport " + std::to_string(r.collisions.size()) +
               " slab contacts, first: section " + std::to_string(r.collisions.front().section) +
               " meets " + r.collisions.front().obstacle + ">";
      });

  py::class_<Scene> scene(m, "Scene", R"doc(
The FCL collision scene: static obstacle boxes (grid tees, slab, ducts, pipes), the carried
component held at the tool, and optionally the robot's link shapes.

Contacts shallower than ``contact_tolerance`` (default 0.5 mm) are not collisions: every body
is tested eroded by it on every face, so a tile resting on the flanges is not colliding.
Continuous sweeps also check the motion between waypoints (linear position + slerp for pose
paths, linear joints for joint paths) by conservative bisection down to ``resolution``
(default 0.1 mm). See gco/scene.hpp for the guarantees.
)doc");
  scene.def(py::init<>())
      .def("__copy__", [](const Scene& s) { return Scene(s); })
      .def("__deepcopy__", [](const Scene& s, const py::dict&) { return Scene(s); },
           py::arg("memo"))
      .def("add_obstacle", &Scene::add_obstacle, py::arg("box"),
           "Adds a static world box (name must be unique and non-empty).")
      .def("add_obstacles", &Scene::add_obstacles, py::arg("boxes"),
           "Adds several boxes; a bad one leaves the scene unchanged.")
      .def_property_readonly("obstacles", &Scene::obstacles, "The obstacle boxes, in order added.")
      .def("set_carried", &Scene::set_carried, py::arg("component_in_tool_frame"), R"doc(
Sets the carried component (the tile); its pose is relative to the tool frame (the tip, tcp).
)doc")
      .def_property_readonly(
          "carried",
          [](const Scene& s) { return s.carried() ? py::cast(*s.carried()) : py::none(); },
          "The carried component (tool frame) or None.")
      .def("clear_carried", &Scene::clear_carried)
      .def_property("contact_tolerance", &Scene::contact_tolerance, &Scene::set_contact_tolerance,
                    "Contacts shallower than this (m) are not collisions.")
      .def_property("resolution", &Scene::resolution, &Scene::set_resolution,
                    "Motion resolution of continuous sweeps (m), finite and >= 1e-6.")
      .def_property_readonly("has_robot", &Scene::has_robot)
      .def_property("holding_links", &Scene::holding_links, &Scene::set_holding_links,
                    "Links the carried component may touch (the tool that holds it).")
      .def_property("robot_checks", &Scene::robot_checks, &Scene::set_robot_checks,
                    "Check the carried component against the robot and robot self-collision.")
      .def(
          "check_cylinder",
          [](const Scene& s, const GeneralizedCylinder& gc, int boundary_samples) {
            py::gil_scoped_release release;
            return s.check_cylinder(gc, boundary_samples);
          },
          py::arg("gc"), py::arg("boundary_samples") = 12, R"doc(
The tube check: every slab between consecutive sections of ``gc`` (the convex hull of
``boundary_samples`` boundary points of its two sections) against the obstacles.

Returns
-------
TubeReport
)doc")
      .def("clear_robot", &Scene::clear_robot)
      .def(
          "check_pose",
          [](const Scene& s, const py::handle& pose) {
            return optional_collision(s.check_pose(pose_arg(pose, "tool_pose")));
          },
          py::arg("tool_pose"), R"doc(
Collision of the carried component at a tool pose (7,) in the world frame.

Returns
-------
Collision or None
)doc")
      .def(
          "check_configuration",
          [](const Scene& s, const py::handle& q) {
            return optional_collision(s.check_configuration(q_arg(q)));
          },
          py::arg("q"), R"doc(
Collision of the robot's links and the carried component at joint values q (dof,).

Returns
-------
Collision or None
)doc")
      .def(
          "check_robot_clearance",
          [](const Scene& s, const py::handle& q, double clearance) {
            return optional_collision(s.check_robot_clearance(q_arg(q), clearance));
          },
          py::arg("q"), py::arg("clearance"), R"doc(
The carried component closer than ``clearance`` (m, the real shapes) to a robot link other
than the holding links at joint values q, or a link inside another non-adjacent link: what a
physically possible start must be free of (Planner.check_start uses it).

Returns
-------
Collision or None
)doc")
      .def(
          "sweep_poses",
          [](const Scene& s, const py::handle& path, bool continuous, bool measure_distance) {
            const std::vector<Pose> poses = poses_arg(path, "tool_path");
            py::gil_scoped_release release;
            return s.sweep_poses(poses, continuous, measure_distance);
          },
          py::arg("tool_path"), py::arg("continuous") = true, py::arg("measure_distance") = true,
          R"doc(
Checks the carried component along a tool path (N, 7); continuous also between waypoints.
measure_distance=False skips min_distance (then nan), several times faster.

Returns
-------
SweepReport
)doc")
      .def(
          "sweep_joints",
          [](const Scene& s, const py::handle& q_path, bool continuous, bool measure_distance) {
            const Eigen::MatrixXd q = matrix_arg(q_path, "q_path", -1, true);
            py::gil_scoped_release release;
            return s.sweep_joints(q, continuous, measure_distance);
          },
          py::arg("q_path"), py::arg("continuous") = true, py::arg("measure_distance") = true,
          R"doc(
Checks the robot's links and the carried component along a joint path (N, dof).

Returns
-------
SweepReport
)doc")
      .def(
          "distance",
          [](const Scene& s, const py::handle& pose) {
            const Pose tool = pose_arg(pose, "tool_pose");
            py::gil_scoped_release release;
            return s.distance(tool);
          },
          py::arg("tool_pose"), R"doc(
Signed distance (m) between the carried component and the obstacles at a tool pose (7,):
> 0 clearance, 0 touching, < 0 minus the deepest penetration; inf with no obstacles.
)doc")
      .def(
          "distance_configuration",
          [](const Scene& s, const py::handle& q) {
            const Eigen::VectorXd joints = q_arg(q);
            py::gil_scoped_release release;
            return s.distance_configuration(joints);
          },
          py::arg("q"), "The same over the robot's links and the carried component at q.")
      .def("__repr__", [](const Scene& s) {
        return "<gco.Scene " + std::to_string(s.obstacles().size()) + " obstacles" +
               (s.carried() ? ", carrying '" + s.carried()->name + "'" : std::string()) +
               (s.has_robot() ? ", with robot" : std::string()) + ">";
      });
  scene.def("set_robot", &Scene::set_robot, py::arg("robot"), R"doc(
Takes the robot's box/cylinder/sphere link shapes and a copy of it for forward kinematics
(the base pose as set on the robot at this call).
)doc");
}

}  // namespace gco::bindings
