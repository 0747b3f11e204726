#include "common.hpp"

namespace gco::bindings {

void bind_types(py::module_& m) {
  py::class_<Demonstration>(m, "Demonstration", R"doc(
A demonstration: timed tool poses in the world frame.

Parameters
----------
time : (N,) array, seconds, strictly increasing
positions : (N, 3) array, metres
orientations : (N, 4) array of unit quaternions (x, y, z, w)

Raises ValueError naming the problem (too few samples, non-finite value, non-unit quaternion,
time not increasing).
)doc")
      .def(py::init([](const py::handle& time, const py::handle& positions,
                       const py::handle& orientations) {
             Demonstration d;
             d.time = vector_arg(time, "time");
             d.positions = positions_arg(positions, "positions");
             d.orientations = matrix_arg(orientations, "orientations", 4, true);
             d.validate();
             return d;
           }),
           py::arg("time"), py::arg("positions"), py::arg("orientations"))
      .def_readonly("time", &Demonstration::time, "(N,) seconds")
      .def_readonly("positions", &Demonstration::positions, "(N, 3) metres")
      .def_readonly("orientations", &Demonstration::orientations, "(N, 4) quaternions (x, y, z, w)")
      .def("__len__", &Demonstration::size)
      .def("__repr__", [](const Demonstration& d) {
        return "<gco.Demonstration " + std::to_string(d.size()) + " samples>";
      })
      .def(py::pickle(
          [](const Demonstration& d) {
            return py::make_tuple(d.time, d.positions, d.orientations);
          },
          [](const py::tuple& t) {
            Demonstration d;
            d.time = t[0].cast<Eigen::VectorXd>();
            d.positions = t[1].cast<Positions>();
            d.orientations = t[2].cast<Quaternions>();
            d.validate();
            return d;
          }));
}

}  // namespace gco::bindings
