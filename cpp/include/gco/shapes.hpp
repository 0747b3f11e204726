#pragma once
/// Collision primitives shared by the robot model, the FCL scene and the placement metric.

#include "gco/types.hpp"

#include <string>

namespace gco {

/// A box with its centre and axes given by `pose`; `size` is the full edge lengths (m).
struct OrientedBox {
  /// the name collision reports give (Collision::obstacle)
  std::string name;
  /// full edge lengths (x, y, z), m
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// centre and axes: world frame (the tool frame for a carried component)
  Pose pose;

  /// The box's volume, m³.
  double volume() const { return size.prod(); }
};

/// One collision primitive of a robot link, as the URDF gives it.
struct LinkShape {
  /// The URDF's primitive.
  enum class Kind { Box, Cylinder, Sphere };
  std::string link;   ///< URDF link name
  /// box, cylinder or sphere
  Kind kind = Kind::Box;
  /// Box: edge lengths (x, y, z). Cylinder: (radius, length, 0), axis along local z.
  /// Sphere: (radius, 0, 0).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Pose origin;        ///< pose of the primitive in the link frame
};

}  // namespace gco
