// Python bindings of the orientation constraint (Eq. 7-9, Table 2's critical orientations).
#include <gco/orientation.hpp>

#include "common.hpp"

#include <string>

namespace gco::bindings {

namespace {

Eigen::Quaterniond quat_arg(const py::handle& obj, const std::string& name) {
  const Eigen::VectorXd v = vector_arg(obj, name, 4);
  if (v.norm() < 1e-12) throw py::value_error(name + " must be a non-zero quaternion (x, y, z, w)");
  const Eigen::Vector4d u = v.normalized();
  return Eigen::Quaterniond(u(3), u(0), u(1), u(2));
}

py::array_t<double> quat_to_array(const Eigen::Quaterniond& q) {
  py::array_t<double> out(4);
  auto r = out.mutable_unchecked<1>();
  r(0) = q.x();
  r(1) = q.y();
  r(2) = q.z();
  r(3) = q.w();
  return out;
}

/// (S, K, 4) sets and optional (S, K) weights → (S, 4) averages.
py::array_t<double> average_quaternion_sets(const py::array& q, const py::handle& weights) {
  const auto sets = q.shape(0), k = q.shape(1);
  if (q.shape(2) != 4 || k == 0) {
    throw py::value_error("q must have shape (S, K, 4) with K >= 1, got (" + std::to_string(sets) +
                          ", " + std::to_string(k) + ", " + std::to_string(q.shape(2)) + ")");
  }
  const RowMatrix flat = matrix_arg(q.attr("reshape")(sets, 4 * k), "q", 4 * k, false, true);
  RowMatrix w;
  if (!weights.is_none()) w = matrix_arg(weights, "weights", k);
  Quaternions out;
  {
    py::gil_scoped_release release;
    out = average_quaternions(flat, w);
  }
  py::array_t<double> result({static_cast<py::ssize_t>(sets), py::ssize_t{4}});
  Eigen::Map<RowMatrix>(result.mutable_data(), sets, 4) = out;
  return result;
}

}  // namespace

void bind_orientation(py::module_& m) {
  m.def(
      "average_quaternion",
      [](const py::handle& q, const py::handle& weights) -> py::array_t<double> {
        const py::array arr = py::array::ensure(q);
        if (arr && arr.ndim() == 3) return average_quaternion_sets(arr, weights);
        const Quaternions qs = matrix_arg(q, "q", 4, true, true);
        Eigen::VectorXd w;
        if (!weights.is_none()) {
          w = vector_arg(weights, "weights");
          if (w.size() != qs.rows()) {
            throw py::value_error("weights has " + std::to_string(w.size()) + " entries for " +
                                  std::to_string(qs.rows()) + " quaternions");
          }
        }
        return quat_to_array(average_quaternion(qs, w));
      },
      py::arg("q"), py::arg("weights") = py::none(), R"doc(
Markley et al. (2007) average quaternion (paper Eq. 7-9).

Parameters
----------
q : (N, 4) array of quaternions (x, y, z, w); rows are normalised, signs do not matter.
    Or (S, K, 4): S sets of K, averaged in one call (the GIL released).
weights : (N,) array of positive weights, optional (default all 1); (S, K) with sets.

Returns
-------
(4,) array, or (S, 4) for sets (row s exactly the average of set s alone)
    The unit eigenvector of the largest eigenvalue of M = Σ w_i q_i q_iᵀ, with w >= 0.

Raises
------
ValueError
    Empty set, zero, negative or non-finite weights, zero or non-finite quaternions.
)doc");

  m.def(
      "insertion_point",
      [](const GeneralizedCylinder& gc, double begin, double end) {
        return insertion_point(gc, InsertionWindow{begin, end});
      },
      py::arg("gc"), py::arg("begin") = InsertionWindow{}.begin,
      py::arg("end") = InsertionWindow{}.end, R"doc(
Insertion point ŝ: the minimum-area section with index in [floor(begin (n-1)), ceil(end (n-1))].

The window excludes the shared start and end where the demonstrations coincide by construction.
)doc");

  py::enum_<CriticalPolicy>(m, "CriticalPolicy", "Where critical orientations are placed.")
      .value("Single", CriticalPolicy::Single, "The paper's single one, at the insertion point.")
      .value("NearPlane", CriticalPolicy::NearPlane,
             "Every waypoint within component_half_diagonal of the installation plane (Table 2).")
      .value("EverySection", CriticalPolicy::EverySection, "One per waypoint.");

  py::enum_<Spread>(m, "Spread", "How NearPlane with k > 0 chooses its k waypoints.")
      .value("Even", Spread::Even, "Evenly by index (Table 2 as the paper describes it).")
      .value("Adaptive", Spread::Adaptive,
             "Greedily where the slerp between keys departs most from the demonstrations' mean.");

  py::class_<CriticalOrientations>(m, "CriticalOrientations",
                                   "Critical orientations: waypoint indices and their averages.")
      .def(py::init([](const py::handle& indices, const py::handle& orientations,
                       Eigen::Index insertion) {
             CriticalOrientations c;
             for (auto i : py::reinterpret_borrow<py::iterable>(indices)) {
               c.indices.push_back(i.cast<Eigen::Index>());
             }
             c.orientations = matrix_arg(orientations, "orientations", 4, true, true);
             if (static_cast<Eigen::Index>(c.indices.size()) != c.orientations.rows()) {
               throw py::value_error("indices and orientations differ in length");
             }
             c.insertion = insertion;
             return c;
           }),
           py::arg("indices"), py::arg("orientations"), py::arg("insertion") = -1)
      .def_property_readonly(
          "indices",
          [](const CriticalOrientations& c) {
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(c.indices.size()));
            auto r = out.mutable_unchecked<1>();
            for (std::size_t i = 0; i < c.indices.size(); ++i) r(static_cast<py::ssize_t>(i)) = c.indices[i];
            return out;
          },
          "(k,) waypoint indices, increasing.")
      .def_property_readonly(
          "orientations", [](const CriticalOrientations& c) { return c.orientations; },
          "(k, 4) quaternions (x, y, z, w).")
      .def_readonly("insertion", &CriticalOrientations::insertion,
                    "Insertion point ŝ as a waypoint index (-1 if before the trajectory).")
      .def("__len__", [](const CriticalOrientations& c) { return c.indices.size(); })
      .def("__repr__", [](const CriticalOrientations& c) {
        return "<gco.CriticalOrientations " + std::to_string(c.indices.size()) +
               " indices, insertion " + std::to_string(c.insertion) + ">";
      });

  m.def(
      "critical_orientations",
      [](const GeneralizedCylinder& gc, CriticalPolicy policy, Eigen::Index k,
         const py::handle& plane_point, const py::handle& plane_normal,
         double component_half_diagonal, double window_begin, double window_end,
         const py::handle& trajectory, Spread spread, const py::handle& profile_start,
         const py::handle& profile_final, Eigen::Index anchored_from) {
        CriticalOptions o;
        o.policy = policy;
        o.k = k;
        o.spread = spread;
        if (!profile_start.is_none()) o.profile_start = quat_arg(profile_start, "profile_start");
        if (!profile_final.is_none()) o.profile_final = quat_arg(profile_final, "profile_final");
        o.plane_point = vector_arg(plane_point, "plane_point", 3);
        o.plane_normal = vector_arg(plane_normal, "plane_normal", 3);
        o.component_half_diagonal = component_half_diagonal;
        o.window = InsertionWindow{window_begin, window_end};
        o.anchored_from = anchored_from;
        std::optional<Positions> traj;
        if (!trajectory.is_none()) {
          if (py::isinstance<Reproduction>(trajectory)) {
            traj = trajectory.cast<const Reproduction&>().positions;
          } else {
            traj = positions_arg(trajectory, "trajectory");
          }
        }
        py::gil_scoped_release release;
        return critical_orientations(gc, o, traj ? &*traj : nullptr);
      },
      py::arg("gc"), py::arg("policy") = CriticalPolicy::Single, py::arg("k") = 0,
      py::arg("plane_point") = Eigen::Vector3d::Zero(),
      py::arg("plane_normal") = Eigen::Vector3d::UnitZ(),
      py::arg("component_half_diagonal") = 0.0,
      py::arg("window_begin") = InsertionWindow{}.begin,
      py::arg("window_end") = InsertionWindow{}.end, py::arg("trajectory") = py::none(),
      py::arg("spread") = Spread::Even, py::arg("profile_start") = py::none(),
      py::arg("profile_final") = py::none(), py::arg("anchored_from") = -1, R"doc(
Critical orientations (paper Fig. 13 and Table 2).

Parameters
----------
gc : GeneralizedCylinder (encoded with orientations)
policy : CriticalPolicy
    Single: the average at the insertion point. NearPlane: every waypoint within
    ``component_half_diagonal`` of the installation plane, plus the insertion point.
    EverySection: every waypoint.
k : int
    NearPlane only: 0 = all near-plane waypoints, else k spread evenly among them; in
    [0, 10^6].
plane_point, plane_normal : (3,) arrays
    The installation plane.
component_half_diagonal : float
    Half the largest bounding-box diagonal of the carried component, metres.
window_begin, window_end : float
    Insertion-point search window (fractions of the sections).
trajectory : (r, 3) array or Reproduction, optional
    Waypoints covering the last r sections (default: the axis Γ). Indices refer to it.
spread : Spread
    NearPlane with k > 0: Even, or Adaptive (see place_keys).
profile_start, profile_final : (4,) quaternions, optional
    Adaptive only: the profile's first and last keys (default identity).
anchored_from : int
    Adaptive only: rows from here on belong to the goal anchoring, which slerps them to the
    seat whatever the keys are, so no key is placed there (default -1: none).

Returns
-------
CriticalOrientations
    ``indices`` (k,), ``orientations`` (k, 4), ``insertion``.
)doc");

  m.def(
      "place_keys",
      [](const py::handle& reference, const std::vector<Eigen::Index>& candidates, Eigen::Index k,
         const py::handle& start, const py::handle& final, const std::vector<Eigen::Index>& forced) {
        const Quaternions ref = matrix_arg(reference, "reference", 4, true, true);
        const Eigen::Quaterniond a = quat_arg(start, "start"), b = quat_arg(final, "final");
        py::gil_scoped_release release;
        return place_keys(ref, candidates, k, a, b, forced);
      },
      py::arg("reference"), py::arg("candidates"), py::arg("k"), py::arg("start"),
      py::arg("final"), py::arg("forced") = std::vector<Eigen::Index>{}, R"doc(
Adaptive key placement for a slerp profile over len(reference) waypoints.

Keys start as ``start`` at 0, ``final`` at the last waypoint and the reference at ``forced``;
then, k times, the candidate where the slerp between its neighbouring keys departs most from
its reference orientation (N, 4) becomes a key (k in [0, 10^6]). Returns the chosen and forced
indices, sorted.
)doc");

  m.def(
      "orientation_profile",
      [](Eigen::Index n, const py::handle& start, const CriticalOrientations& critical,
         const py::handle& final) {
        const Eigen::Quaterniond a = quat_arg(start, "start"), b = quat_arg(final, "final");
        py::gil_scoped_release release;
        return orientation_profile(n, a, critical, b);
      },
      py::arg("n"), py::arg("start"), py::arg("critical"), py::arg("final"), R"doc(
(n, 4) orientation per waypoint: slerp between ``start`` at 0, the critical orientations at their
indices, and ``final`` at n - 1 (quaternions x, y, z, w; consecutive rows share a hemisphere).
ValueError for n outside [1, 10^6] or critical indices outside [0, n - 1] or not increasing.
)doc");
}

}  // namespace gco::bindings
