// Python bindings of the generalized cylinder (Eq. 1-6) and the reproduction (Eq. 3-5).
#include <gco/generalized_cylinder.hpp>

#include "common.hpp"

#include <cmath>
#include <string>

namespace gco::bindings {

namespace {

std::string shape_text(const py::array& a) {
  std::string shape = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
  return shape + (a.ndim() == 1 ? ",)" : ")");
}

// (m, n, k) array-like → m matrices n × k, or a sequence of (n, k) arrays.
template <int K>
std::vector<Eigen::Matrix<double, Eigen::Dynamic, K>> stack_arg(const py::handle& obj,
                                                                 const std::string& name) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, K>;
  std::vector<Mat> out;
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    const auto seq = py::reinterpret_borrow<py::sequence>(obj);
    for (std::size_t i = 0; i < seq.size(); ++i) {
      out.push_back(matrix_arg(seq[i], name + "[" + std::to_string(i) + "]", K));
    }
    return out;
  }
  const auto a = float_array_arg(obj, name);
  if (a.ndim() != 3 || a.shape(2) != K) {
    throw py::value_error(name + " must have shape (m, n, " + std::to_string(K) + "), got " +
                          shape_text(a));
  }
  const py::ssize_t m = a.shape(0), n = a.shape(1);
  const double* d = a.data();
  for (py::ssize_t i = 0; i < m; ++i) {
    Mat mat(n, K);
    for (py::ssize_t s = 0; s < n; ++s) {
      for (int c = 0; c < K; ++c) {
        const double v = d[(i * n + s) * K + c];
        if (!std::isfinite(v)) {
          throw py::value_error(name + " has a non-finite value at [" + std::to_string(i) + ", " +
                                std::to_string(s) + ", " + std::to_string(c) + "]");
        }
        mat(s, c) = v;
      }
    }
    out.push_back(std::move(mat));
  }
  return out;
}

// Orientations given but empty ([], (), a (0, 4) or a (0, n, 4) array) are an error, all with
// one message: no orientations is None (or the argument omitted), never an empty set.
void reject_empty(const py::handle& obj, const std::string& name) {
  std::string shape;
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    if (py::len(obj) != 0) return;
    shape = "(0,)";  // what numpy makes of an empty sequence
  } else {
    const auto a = float_array_arg(obj, name);
    if (a.size() != 0) return;
    shape = shape_text(a);
  }
  throw py::value_error(name + " is empty (shape " + shape + "): pass None, or omit it, for a " +
                        "cylinder without orientations, else an (m, n, 4) array");
}

bool aligned_set_bound() { return py::detail::get_type_info(typeid(AlignedSet)) != nullptr; }

AlignedSet aligned_arg(const py::handle& positions, const py::handle& orientations) {
  AlignedSet set;
  if (aligned_set_bound() && py::isinstance<AlignedSet>(positions)) {
    set = positions.cast<AlignedSet>();
    if (!orientations.is_none()) {
      throw py::value_error("orientations must be None when an AlignedSet is given");
    }
    return set;
  }
  set.positions = stack_arg<3>(positions, "positions");
  if (!orientations.is_none()) {
    reject_empty(orientations, "orientations");
    set.orientations = stack_arg<4>(orientations, "orientations");
    for (std::size_t i = 0; i < set.orientations.size(); ++i) {
      const auto& q = set.orientations[i];
      for (Eigen::Index s = 0; s < q.rows(); ++s) {
        if (std::abs(q.row(s).norm() - 1.0) > 1e-5) {
          throw py::value_error("orientations[" + std::to_string(i) + "] row " +
                                std::to_string(s) + " is not a unit quaternion");
        }
      }
    }
  }
  return set;
}

template <int K>
py::array_t<double> stack_to_array(const std::vector<Eigen::Matrix<double, Eigen::Dynamic, K>>& v) {
  const py::ssize_t m = static_cast<py::ssize_t>(v.size());
  const py::ssize_t n = v.empty() ? 0 : v.front().rows();
  py::array_t<double> out({m, n, static_cast<py::ssize_t>(K)});
  auto r = out.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < m; ++i)
    for (py::ssize_t s = 0; s < n; ++s)
      for (py::ssize_t c = 0; c < K; ++c) r(i, s, c) = v[static_cast<std::size_t>(i)](s, c);
  return out;
}

Eigen::Vector3d point_arg(const py::handle& obj, const std::string& name) {
  return vector_arg(obj, name, 3);
}

}  // namespace

void bind_cylinder(py::module_& m) {
  py::class_<GeneralizedCylinder>(m, "GeneralizedCylinder", R"doc(
A generalized cylinder encoded from m >= 3 aligned demonstrations (paper Eq. 1-2, 6).

Build it with ``GeneralizedCylinder.encode``. The centre axis is the mean of the aligned
positions; frames are rotation-minimizing (double reflection), not Frenet, so they are defined on
straight segments and do not flip at inflections. Each cross section is a closed periodic cubic
spline through the m points, in polar form in the section's whitened coordinates: exact for
points on a circle or ellipse and star-shaped about the axis, so the boundary point along a ray
is unique. Degenerate sections (coincident or collinear points) are a circle of
``minimum_radius``; no query returns NaN.
)doc")
      .def_static(
          "encode",
          [](const py::handle& positions, const py::handle& orientations, double minimum_radius,
             int boundary_samples, double tangent_span) {
            AlignedSet set = aligned_arg(positions, orientations);
            CylinderOptions opt;
            opt.minimum_radius = minimum_radius;
            opt.boundary_samples = boundary_samples;
            opt.tangent_span = tangent_span;
            py::gil_scoped_release release;
            return GeneralizedCylinder::encode(set, opt);
          },
          py::arg("positions"), py::arg("orientations") = py::none(),
          py::arg("minimum_radius") = CylinderOptions{}.minimum_radius,
          py::arg("boundary_samples") = CylinderOptions{}.boundary_samples,
          py::arg("tangent_span") = CylinderOptions{}.tangent_span, R"doc(
Encode a generalized cylinder.

Parameters
----------
positions : (m, n, 3) array, a sequence of m (n, 3) arrays, or a gco.AlignedSet
    Aligned demonstration positions, metres; m >= 3, n >= 2.
orientations : (m, n, 4) array of unit quaternions (x, y, z, w), optional
    Needed by the orientation constraint. None (the default) means none; an empty one ([],
    a (0, 4) array) is an error. Must be None when an AlignedSet is given.
minimum_radius : float
    Radius floor and the radius of degenerate sections, metres.
boundary_samples : int
    Default boundary resolution of ``mesh``.
tangent_span : float
    Axis tangents are central chords reaching at least this far on each side, metres (keeps
    section planes steady where the demonstrations hover while the tile tilts).

Returns
-------
GeneralizedCylinder

Raises
------
ValueError
    Fewer than 3 or more than 200 demonstrations, wrong shapes, empty orientations, mismatched
    lengths, non-finite values.
)doc")
      .def_property_readonly("sections", &GeneralizedCylinder::sections, "Number of sections n.")
      .def_property_readonly(
          "axis", [](const GeneralizedCylinder& gc) { return gc.axis(); },
          "(n, 3) centre axis Γ, the mean of the aligned positions (Eq. 2).")
      .def_property_readonly(
          "areas", [](const GeneralizedCylinder& gc) { return gc.areas(); },
          "(n,) section areas, Eq. 6 (½∮ x dy − y dx), m².")
      .def_property_readonly(
          "minimum_radius",
          [](const GeneralizedCylinder& gc) { return gc.options().minimum_radius; },
          "Radius floor of every section, metres.")
      .def_property_readonly(
          "positions",
          [](const GeneralizedCylinder& gc) { return stack_to_array<3>(gc.demonstrations().positions); },
          "(m, n, 3) the aligned positions it was encoded from.")
      .def_property_readonly(
          "orientations",
          [](const GeneralizedCylinder& gc) -> py::object {
            if (gc.demonstrations().orientations.empty()) return py::none();
            return stack_to_array<4>(gc.demonstrations().orientations);
          },
          "(m, n, 4) the aligned orientations, or None.")
      .def("__len__", &GeneralizedCylinder::sections)
      .def("frame", &GeneralizedCylinder::frame, py::arg("s"), R"doc(
(3, 3) frame of section s; columns tangent, ν, ξ (rotation-minimizing).
)doc")
      .def(
          "frames",
          [](const GeneralizedCylinder& gc) {
            py::array_t<double> out({static_cast<py::ssize_t>(gc.sections()), py::ssize_t(3), py::ssize_t(3)});
            auto r = out.mutable_unchecked<3>();
            for (Eigen::Index s = 0; s < gc.sections(); ++s) {
              const Eigen::Matrix3d F = gc.frame(s);
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) r(s, i, j) = F(i, j);
            }
            return out;
          },
          "(n, 3, 3) all frames; [s, :, 0] tangent, [s, :, 1] ν, [s, :, 2] ξ.")
      .def(
          "boundary_radius",
          [](const GeneralizedCylinder& gc, Eigen::Index s, const py::handle& angle) -> py::object {
            const bool is_array =
                py::isinstance<py::array>(angle) && py::reinterpret_borrow<py::array>(angle).ndim() > 0;
            if (!is_array && (py::isinstance<py::array>(angle) || !py::isinstance<py::sequence>(angle))) {
              // a scalar: Python's, numpy's or a 0-d array
              double a = 0.0;
              try {
                a = py::float_(py::reinterpret_borrow<py::object>(angle)).cast<double>();
              } catch (const py::error_already_set&) {
                throw py::value_error("angle must be a number or a 1-D array");
              }
              return py::float_(gc.boundary_radius(s, a));
            }
            const Eigen::VectorXd a = vector_arg(angle, "angle");
            Eigen::VectorXd r(a.size());
            for (Eigen::Index i = 0; i < a.size(); ++i) r(i) = gc.boundary_radius(s, a(i));
            return py::cast(r);
          },
          py::arg("s"), py::arg("angle"), R"doc(
|g_s Γ(s)|: distance from the axis to the boundary along the ray at ``angle`` (radians from ν
towards ξ) in section s. ``angle`` may be a float or a 1-D array.
)doc")
      .def("boundary_point", &GeneralizedCylinder::boundary_point, py::arg("s"), py::arg("angle"),
           "g_s: (3,) boundary point of section s along the ray at ``angle``.")
      .def("area", &GeneralizedCylinder::area, py::arg("s"), "Area of section s (Eq. 6), m².")
      .def("degenerate", &GeneralizedCylinder::degenerate, py::arg("s"),
           "True when section s is the minimum-radius circle.")
      .def(
          "local",
          [](const GeneralizedCylinder& gc, Eigen::Index s, const py::handle& p) {
            return gc.local(s, point_arg(p, "p"));
          },
          py::arg("s"), py::arg("p"), "(2,) coordinates of p in the (ν, ξ) plane of section s.")
      .def(
          "contains",
          [](const GeneralizedCylinder& gc, const py::handle& p) -> py::object {
            const Eigen::MatrixXd pts = matrix_arg(p, "p", 3, true);
            if (py::array_t<double>::ensure(p).ndim() == 1) {
              return py::bool_(gc.contains(pts.row(0).transpose()));
            }
            std::vector<char> inside(static_cast<std::size_t>(pts.rows()));
            {
              py::gil_scoped_release release;  // O(N·n): each point scans the sections
              for (Eigen::Index i = 0; i < pts.rows(); ++i) {
                inside[static_cast<std::size_t>(i)] = gc.contains(pts.row(i).transpose());
              }
            }
            py::array_t<bool> out(pts.rows());
            auto r = out.mutable_unchecked<1>();
            for (Eigen::Index i = 0; i < pts.rows(); ++i) r(i) = inside[static_cast<std::size_t>(i)] != 0;
            return out;
          },
          py::arg("p"), R"doc(
Whether p (3,) lies inside the tube, or a (N,) bool array for p of shape (N, 3).
)doc")
      .def(
          "section_of",
          [](const GeneralizedCylinder& gc, const py::handle& p) -> py::object {
            const auto s = gc.section_of(point_arg(p, "p"));
            if (!s) return py::none();
            return py::int_(*s);
          },
          py::arg("p"), "Index of the section containing p, or None when p is outside.")
      .def(
          "nearest_section",
          [](const GeneralizedCylinder& gc, const py::handle& p) {
            return gc.nearest_section(point_arg(p, "p"));
          },
          py::arg("p"), "Index of the section whose plane p lies on (no inside test).")
      .def("sample", &GeneralizedCylinder::sample, py::arg("s"), py::arg("seed") = 0, R"doc(
A (3,) point uniformly distributed inside section s, reproducible from ``seed``.
)doc")
      .def("mesh", py::overload_cast<int>(&GeneralizedCylinder::mesh, py::const_),
           py::arg("boundary_samples") = 64,
           py::call_guard<py::gil_scoped_release>(), R"doc(
(n * boundary_samples, 3) boundary points for plotting; row s * boundary_samples + j is g_s at
angle 2πj / boundary_samples. ValueError for boundary_samples outside [3, 4096] or more than
10^7 points (n * boundary_samples).
)doc")
      .def("__repr__", [](const GeneralizedCylinder& gc) {
        return "<gco.GeneralizedCylinder " + std::to_string(gc.demonstrations().demonstrations()) +
               " demonstrations, " + std::to_string(gc.sections()) + " sections>";
      });

  py::class_<Reproduction>(m, "Reproduction", "A trajectory reproduced inside a GC (Eq. 3-5).")
      .def_property_readonly(
          "positions", [](const Reproduction& r) { return r.positions; },
          "(n - start_section, 3) waypoints, one per section from start_section on.")
      .def_readonly("similarity_ratio", &Reproduction::similarity_ratio,
                    "η = |p0 Γ| / |g Γ| (> 1 when p0 is outside the section).")
      .def_readonly("start_section", &Reproduction::start_section, "First section.")
      .def("__len__", [](const Reproduction& r) { return r.positions.rows(); })
      .def("__repr__", [](const Reproduction& r) {
        return "<gco.Reproduction " + std::to_string(r.positions.rows()) +
               " waypoints, similarity_ratio " + std::to_string(r.similarity_ratio) + ">";
      });

  m.def(
      "reproduce",
      [](const GeneralizedCylinder& gc, const py::handle& p0, Eigen::Index start,
         const py::handle& first_waypoint) {
        const Eigen::Vector3d p = point_arg(p0, "p0");
        std::optional<Eigen::Vector3d> w;
        if (!first_waypoint.is_none()) w = point_arg(first_waypoint, "first_waypoint");
        py::gil_scoped_release release;
        return reproduce(gc, p, start, w);
      },
      py::arg("gc"), py::arg("p0"), py::arg("start") = 0, py::arg("first_waypoint") = py::none(),
      R"doc(
Reproduce a trajectory inside the GC (Eq. 3-5).

Parameters
----------
gc : GeneralizedCylinder
p0 : (3,) array
    Start point; projected onto the plane of section ``start`` (row 0 of the result).
start : int
    Section to start from.
first_waypoint : (3,) array, optional
    The paper's vertex case: used on section start + 1 and η is taken from it; row 0 is p0.

Returns
-------
Reproduction
    ``positions`` (n - start, 3), ``similarity_ratio`` η, ``start_section``.
)doc");
}

}  // namespace gco::bindings
