// gco.OrientedBox and the paper's placement metric.
#include "common.hpp"

#include <gco/volume.hpp>

namespace gco::bindings {

namespace {

OrientedBox make_box(const std::string& name, const py::handle& size, const py::handle& pose) {
  OrientedBox b;
  b.name = name;
  b.size = vector_arg(size, "size", 3);
  b.pose = pose_arg(pose, "pose");
  validate_box(b, "OrientedBox");
  return b;
}

}  // namespace

void bind_volume(py::module_& m) {
  py::class_<OrientedBox>(m, "OrientedBox", R"doc(
A box: centre and axes given by its pose, full edge lengths in metres.

Parameters
----------
name : str
    What it is ("tile", "flange_x3", "duct"): collisions report it.
size : (3,) array
    Edge lengths (m), each positive.
pose : (7,) array
    Centre and orientation (x, y, z, qx, qy, qz, qw), unit quaternion.

Raises ValueError for a non-positive or non-finite size or a bad pose.
)doc")
      .def(py::init(&make_box), py::arg("name"), py::arg("size"), py::arg("pose"))
      .def_readwrite("name", &OrientedBox::name, "The box's name")
      .def_property(
          "size", [](const OrientedBox& b) { return Eigen::Vector3d(b.size); },
          [](OrientedBox& b, const py::handle& size) {
            OrientedBox c = b;
            c.size = vector_arg(size, "size", 3);
            validate_box(c, "OrientedBox");
            b = c;
          },
          "(3,) edge lengths, m")
      .def_property(
          "pose", [](const OrientedBox& b) { return pose_to_array(b.pose); },
          [](OrientedBox& b, const py::handle& pose) { b.pose = pose_arg(pose, "pose"); },
          "(7,) centre and orientation (x, y, z, qx, qy, qz, qw)")
      .def("volume", &OrientedBox::volume, "Volume in m³.")
      .def("__repr__",
           [](const OrientedBox& b) {
             return "<gco.OrientedBox '" + b.name + "' size (" + std::to_string(b.size.x()) + ", " +
                    std::to_string(b.size.y()) + ", " + std::to_string(b.size.z()) + ")>";
           })
      .def(py::pickle(
          [](const OrientedBox& b) { return py::make_tuple(b.name, b.size, pose_to_array(b.pose)); },
          [](const py::tuple& t) {
            return make_box(t[0].cast<std::string>(), t[1], t[2]);
          }));

  m.def("intersection_volume", &intersection_volume, py::arg("a"), py::arg("b"), R"doc(
Exact volume of the intersection of two oriented boxes (m³).

Box ``a`` is clipped as a convex polyhedron by the six half-spaces of ``b``; the volume of the
result follows from the divergence theorem. Touching boxes give 0.
)doc");
  m.def("volumetric_difference", &volumetric_difference, py::arg("desired"), py::arg("placed"),
        R"doc(
The paper's placement metric: volume(desired) − volume(desired ∩ placed), in m³.

0 for a perfect placement, ``desired.volume()`` when the boxes do not overlap.
)doc");
  m.def(
      "volumetric_threshold",
      [](const py::handle& size) { return volumetric_threshold(vector_arg(size, "tile_size", 3)); },
      py::arg("tile_size"), R"doc(
Success threshold for a tile of these edge lengths (m³): largest side × smallest side × 0.005 m.

The paper's 60 cm × 1 cm × 0.5 cm = 30 cm³ rule, i.e. the volume a 5 mm lateral shift uncovers.
)doc");
}

}  // namespace gco::bindings
