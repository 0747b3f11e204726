// gco._core: the compiled half of the gco package. Python orchestrates, this computes.
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "gco core (C++): kinematics, learning, collision and planning";
  m.attr("__version__") = "0.1.0";
  using namespace gco::bindings;
  bind_types(m);
  bind_robot(m);
  bind_preprocessing(m);
  bind_cylinder(m);
  bind_orientation(m);
  bind_volume(m);  // before the scene: its signatures name OrientedBox
  bind_scene(m);
  bind_planner(m);
  bind_passage(m);
  bind_transfer(m);  // after the scene and the robot: its signature names both
  bind_files(m);
}
