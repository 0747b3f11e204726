// Whether a tile passes a grid opening: the geometry behind the expert's twist and tilt.
#include "common.hpp"

#include <gco/passage.hpp>

namespace gco::bindings {

void bind_passage(py::module_& m) {
  py::class_<Passage>(m, "Passage", "A tile's passage through a grid opening at one twist.")
      .def_readonly("minimum_tilt", &Passage::minimum_tilt,
                    "The smallest tilt (rad) whose slice through the tees fits the opening")
      .def_readonly("height", &Passage::height,
                    "Height (m) above the grid plane a rigid slide at that tilt needs")
      .def("__repr__", [](const Passage& p) {
        return "<gco.Passage minimum_tilt " + std::to_string(p.minimum_tilt) + " rad, height " +
               std::to_string(p.height) + " m>";
      });
  m.def("slice_width", &slice_width, py::arg("thickness"), py::arg("tilt"), py::arg("layer"),
        R"doc(
Width (m) of a tilted tile's slice through a horizontal layer of height ``layer``:
thickness / sin(tilt) + layer / tan(tilt). ValueError unless 0 < tilt <= pi/2.
)doc");
  m.def(
      "slice_fits",
      [](double chord, double width, double twist, const py::handle& opening) {
        return slice_fits(chord, width, twist, vector_arg(opening, "opening", 2));
      },
      py::arg("chord"), py::arg("width"), py::arg("twist"), py::arg("opening"), R"doc(
True when a slice chord x width, twisted by ``twist`` (rad) from the opening's first axis, fits
the opening (along that axis, across it): chord cos + width sin <= opening[0] and
chord sin + width cos <= opening[1].
)doc");
  m.def(
      "opening_passage",
      [](const py::handle& tile, const py::handle& opening, double tee_depth, double twist) {
        return opening_passage(vector_arg(tile, "tile", 3), vector_arg(opening, "opening", 2),
                               tee_depth, twist);
      },
      py::arg("tile"), py::arg("opening"), py::arg("tee_depth"), py::arg("twist"), R"doc(
The minimum tilt at which a tile (chord, length, thickness) twisted by ``twist`` (rad) passes an
opening (along the chord's axis, across it) through tees ``tee_depth`` deep, and the height above
the grid plane of a rigid slide at that tilt. RuntimeError when no tilt passes.
)doc");
  m.def("minimum_roll", &minimum_roll, py::arg("chord"), py::arg("thickness"), py::arg("opening"),
        R"doc(
The smallest roll (rad) about a tile's length at which its cross-section spans at most
``opening``: chord cos + thickness sin <= opening; 0 when the chord fits unrolled. RuntimeError
when the thickness alone exceeds the opening.
)doc");
  m.def(
      "component_half_diagonal",
      [](const py::handle& size) { return component_half_diagonal(vector_arg(size, "size", 3)); },
      py::arg("size"), R"doc(
Half the diagonal of a box of these edge lengths (m): the near-plane rule's
``component_half_diagonal``, for square and rectangular tiles alike.
)doc");
  m.def("passage_height", &passage_height, py::arg("length"), py::arg("thickness"),
        py::arg("tee_depth"), py::arg("tilt"), R"doc(
Height (m) above the grid plane of a tile (length, thickness) tilted by ``tilt`` with its near
edge at the top of the tees: tee_depth + length sin(tilt) + thickness cos(tilt).
)doc");
}

}  // namespace gco::bindings
