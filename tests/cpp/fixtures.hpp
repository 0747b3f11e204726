#pragma once
// Small builders shared by the scene, robot-scene and planner tests.

#include <gco/robot.hpp>
#include <gco/shapes.hpp>

#include <string>

namespace gco::test {

inline OrientedBox make_box(const std::string& name, Eigen::Vector3d size, Eigen::Vector3d centre,
                            Eigen::Quaterniond q = Eigen::Quaterniond::Identity()) {
  OrientedBox b;
  b.name = name;
  b.size = size;
  b.pose.position = centre;
  b.pose.orientation = q;
  return b;
}

/// The bundled 595 x 595 x 15 mm tile as carried: its underside on the tool tip.
inline OrientedBox tile_in_tool() {
  return make_box("tile", {0.595, 0.595, 0.015}, {0, 0, 0.0075});
}

inline Robot kr120() {
  return Robot::from_urdf_file(std::string(GCO_ASSETS_DIR) + "/urdf/kuka_kr120r2500pro.urdf",
                               "base_link", "tcp");
}

}  // namespace gco::test
