// Preprocessing (step 1) and the AlignedSet value type every later stage accepts.
#include "common.hpp"

#include <gco/preprocessing.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace gco::bindings {

namespace {

using FloatArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

FloatArray float_array(const py::handle& obj, const std::string& name) {
  return float_array_arg(obj, name);
}

std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (i + 1 < a.ndim()) s += ", ";
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// (m, n, cols) array-like → m matrices n × cols; finite; m, n >= 1.
template <int Cols>
std::vector<Eigen::Matrix<double, Eigen::Dynamic, Cols>> stack_arg(const py::handle& obj,
                                                                   const std::string& name) {
  FloatArray a = float_array(obj, name);
  if (!a) throw py::value_error(name + " must be an array of numbers");
  if (a.ndim() != 3 || a.shape(2) != Cols) {
    throw py::value_error(name + " must have shape (m, n, " + std::to_string(Cols) + "), got " +
                          shape_str(a));
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(name + " is empty");
  const auto m = a.shape(0), n = a.shape(1);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Cols>> out(static_cast<std::size_t>(m));
  auto r = a.unchecked<3>();
  for (py::ssize_t k = 0; k < m; ++k) {
    auto& mat = out[static_cast<std::size_t>(k)];
    mat.resize(n, Cols);
    for (py::ssize_t i = 0; i < n; ++i) {
      for (py::ssize_t c = 0; c < Cols; ++c) {
        const double v = r(k, i, c);
        if (!std::isfinite(v)) {
          throw py::value_error(name + " has a non-finite value at [" + std::to_string(k) + ", " +
                                std::to_string(i) + ", " + std::to_string(c) + "]");
        }
        mat(i, c) = v;
      }
    }
  }
  return out;
}

AlignedSet aligned_set_from(const py::handle& positions, const py::handle& orientations) {
  AlignedSet set;
  set.positions = stack_arg<3>(positions, "positions");
  set.orientations = stack_arg<4>(orientations, "orientations");
  const auto m = set.positions.size();
  const Eigen::Index n = set.positions.front().rows();
  if (set.orientations.size() != m || set.orientations.front().rows() != n) {
    throw py::value_error("orientations must have shape (" + std::to_string(m) + ", " +
                          std::to_string(n) + ", 4) to match positions, got (" +
                          std::to_string(set.orientations.size()) + ", " +
                          std::to_string(set.orientations.front().rows()) + ", 4)");
  }
  for (std::size_t k = 0; k < m; ++k) {
    auto& q = set.orientations[k];
    for (Eigen::Index i = 0; i < n; ++i) {
      const double norm = q.row(i).norm();
      if (std::abs(norm - 1.0) > 1e-5) {
        throw py::value_error("orientations[" + std::to_string(k) + ", " + std::to_string(i) +
                              "] is not a unit quaternion (norm " + std::to_string(norm) + ")");
      }
      q.row(i) /= norm;
    }
  }
  return set;
}

template <typename Matrix>
py::array_t<double> stack_to_array(const std::vector<Matrix>& mats, py::ssize_t cols) {
  const auto m = static_cast<py::ssize_t>(mats.size());
  const py::ssize_t n = mats.empty() ? 0 : static_cast<py::ssize_t>(mats.front().rows());
  py::array_t<double> out({m, n, cols});
  auto w = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < m; ++k) {
    const auto& mat = mats[static_cast<std::size_t>(k)];
    for (py::ssize_t i = 0; i < n; ++i) {
      for (py::ssize_t c = 0; c < cols; ++c) w(k, i, c) = mat(i, c);
    }
  }
  return out;
}

template <typename T>
py::array_t<T> vector_to_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<std::int64_t> indices_to_array(const std::vector<Eigen::Index>& v) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(v.size()));
  auto* d = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = static_cast<std::int64_t>(v[i]);
  return out;
}

std::vector<Eigen::Index> indices_arg(const py::handle& obj, const std::string& name) {
  if (obj.is_none()) return {};
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(name + " must be a sequence of integers");
  if (a.size() == 0) return {};
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error(name + " must be integers, got dtype " +
                          std::string(py::str(a.dtype())));
  }
  if (a.ndim() != 1) throw py::value_error(name + " must be 1-D, got shape " + shape_str(a));
  const auto ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Eigen::Index> out(static_cast<std::size_t>(ints.size()));
  for (py::ssize_t i = 0; i < ints.size(); ++i) out[static_cast<std::size_t>(i)] = ints.data()[i];
  return out;
}

std::vector<Demonstration> demos_arg(const py::handle& obj, const std::string& name) {
  if (obj.is_none() || !py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj)) {
    throw py::value_error(name + " must be a sequence of gco.Demonstration");
  }
  std::vector<Demonstration> out;
  const auto seq = py::reinterpret_borrow<py::sequence>(obj);
  for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(seq.size()); ++i) {
    const py::object item = seq[i];
    if (!py::isinstance<Demonstration>(item)) {
      throw py::value_error(name + "[" + std::to_string(i) + "] is not a gco.Demonstration");
    }
    out.push_back(item.cast<Demonstration>());
  }
  return out;
}

}  // namespace

void bind_preprocessing(py::module_& m) {
  py::class_<AlignedSet>(m, "AlignedSet", R"doc(
m demonstrations aligned to a common length n: row s of every member is the same phase.

The input of the generalized cylinder and the planner. ``gco.preprocess`` makes one; it can
also be built from arrays.

Parameters
----------
positions : (m, n, 3) array, metres
orientations : (m, n, 4) array of unit quaternions (x, y, z, w)

Raises ValueError on wrong shapes, mismatched m or n, non-finite values or non-unit
quaternions (tolerance 1e-5; accepted ones are renormalised).
)doc")
      .def(py::init(&aligned_set_from), py::arg("positions"), py::arg("orientations"))
      .def_property_readonly(
          "positions", [](const AlignedSet& s) { return stack_to_array(s.positions, 3); },
          "(m, n, 3) aligned positions, metres (a copy)")
      .def_property_readonly(
          "orientations", [](const AlignedSet& s) { return stack_to_array(s.orientations, 4); },
          "(m, n, 4) aligned unit quaternions (x, y, z, w) (a copy)")
      .def_property_readonly("demonstrations", &AlignedSet::demonstrations, "m")
      .def_property_readonly("samples", &AlignedSet::samples, "n")
      .def("__len__", &AlignedSet::demonstrations)
      .def("__repr__",
           [](const AlignedSet& s) {
             return "<gco.AlignedSet " + std::to_string(s.demonstrations()) + " x " +
                    std::to_string(s.samples()) + ">";
           })
      .def(py::pickle(
          [](const AlignedSet& s) {
            return py::make_tuple(stack_to_array(s.positions, 3), stack_to_array(s.orientations, 4));
          },
          [](const py::tuple& t) {
            if (t.size() != 2) throw py::value_error("bad AlignedSet pickle");
            return aligned_set_from(t[0], t[1]);
          }));

  py::enum_<AlignmentReference>(m, "AlignmentReference", "Which demonstration DTW aligns onto.")
      .value("Medoid", AlignmentReference::Medoid,
             "the demo with the least total DTW cost to the others")
      .value("First", AlignmentReference::First, "demonstration 0");

  py::class_<PreprocessOptions>(m, "PreprocessOptions", R"doc(
Options of ``gco.preprocess``. Every field is a keyword of the constructor; the defaults are
the C++ struct's (gco/preprocessing.hpp), ``repr(PreprocessOptions())`` shows them.
)doc")
      .def(py::init([](const py::kwargs& kwargs) {
        return options_from_kwargs<PreprocessOptions>(kwargs, "PreprocessOptions");
      }))
      .def_readwrite("samples", &PreprocessOptions::samples,
                     "n, samples per aligned demonstration (the paper's 1,500)")
      .def_readwrite("eps_position", &PreprocessOptions::eps_position,
                     "RDP position tolerance, m")
      .def_readwrite("eps_angle", &PreprocessOptions::eps_angle, "RDP orientation tolerance, rad")
      .def_readwrite("idle_position", &PreprocessOptions::idle_position,
                     "a sample is idle when neither position (m) ...")
      .def_readwrite("idle_angle", &PreprocessOptions::idle_angle,
                     "... nor orientation (rad) moved by more")
      .def_readwrite("angle_scale", &PreprocessOptions::angle_scale,
                     "metres of arc length per radian of rotation when resampling")
      .def_readwrite("band", &PreprocessOptions::band,
                     "Sakoe-Chiba band half-width in samples; < 0 for none")
      .def_readwrite("reference", &PreprocessOptions::reference, "AlignmentReference")
      // The robust steps (see preprocessing.hpp for what each does).
      .def_readwrite("smooth", &PreprocessOptions::smooth, "smooth each demo (GCV strength)")
      .def_readwrite("smoothing_max_period", &PreprocessOptions::smoothing_max_period,
                     "s: cap of the smoother's half-gain period")
      .def_readwrite("reject_outliers", &PreprocessOptions::reject_outliers,
                     "drop demos that disagree with the consensus (kept >= min_demonstrations)")
      .def_readwrite("outlier_threshold", &PreprocessOptions::outlier_threshold)
      .def_readwrite("outlier_ratio", &PreprocessOptions::outlier_ratio)
      .def_readwrite("outlier_path_ratio", &PreprocessOptions::outlier_path_ratio)
      .def_readwrite("outlier_path_floor", &PreprocessOptions::outlier_path_floor)
      .def_readwrite("outlier_end_floor", &PreprocessOptions::outlier_end_floor)
      .def_readwrite("min_demonstrations", &PreprocessOptions::min_demonstrations)
      .def_readwrite("trusted", &PreprocessOptions::trusted,
                     "input indices never dropped as outliers (a corrective demonstration)")
      .def_readwrite("end_tolerance", &PreprocessOptions::end_tolerance)
      .def_readwrite("end_angle_tolerance", &PreprocessOptions::end_angle_tolerance)
      .def_readwrite("max_disagreement", &PreprocessOptions::max_disagreement)
      .def("__repr__", [](const PreprocessOptions& o) {
        return "PreprocessOptions(samples=" + std::to_string(o.samples) +
               ", eps_position=" + std::to_string(o.eps_position) +
               ", eps_angle=" + std::to_string(o.eps_angle) +
               ", idle_position=" + std::to_string(o.idle_position) +
               ", idle_angle=" + std::to_string(o.idle_angle) +
               ", angle_scale=" + std::to_string(o.angle_scale) +
               ", band=" + std::to_string(o.band) + ", reference=" +
               (o.reference == AlignmentReference::Medoid ? "Medoid" : "First") + ")";
      });

  py::class_<PreprocessReport>(m, "PreprocessReport",
                               "What preprocess did, one entry per demonstration (input order).")
      .def_property_readonly(
          "raw_samples", [](const PreprocessReport& r) { return indices_to_array(r.raw_samples); },
          "(m,) samples as recorded")
      .def_property_readonly(
          "idle_removed", [](const PreprocessReport& r) { return indices_to_array(r.idle_removed); },
          "(m,) samples removed as idle")
      .def_property_readonly(
          "keypoints", [](const PreprocessReport& r) { return indices_to_array(r.keypoints); },
          "(m,) RDP key points kept (incl. first and last)")
      .def_property_readonly(
          "dtw_costs", [](const PreprocessReport& r) { return vector_to_array(r.dtw_costs); },
          "(m,) DTW cost to the reference (0 for the reference)")
      .def_property_readonly(
          "eps_position_used",
          [](const PreprocessReport& r) { return vector_to_array(r.eps_position_used); },
          "(m,) RDP position tolerance used (coarsened when noise would pin > n/2 key points)")
      .def_property_readonly(
          "eps_angle_used",
          [](const PreprocessReport& r) { return vector_to_array(r.eps_angle_used); },
          "(m,) RDP angle tolerance used")
      .def_readonly("reference", &PreprocessReport::reference,
                    "index (into the input) of the reference demonstration")
      .def_property_readonly(
          "noise_position", [](const PreprocessReport& r) { return vector_to_array(r.noise_position); },
          "(m,) rms removed by smoothing, m (a noise estimate)")
      .def_property_readonly(
          "noise_angle", [](const PreprocessReport& r) { return vector_to_array(r.noise_angle); },
          "(m,) rms angle removed by smoothing, rad")
      .def_property_readonly(
          "path_score", [](const PreprocessReport& r) { return vector_to_array(r.path_score); },
          "(m,) consensus path distance, m")
      .def_property_readonly(
          "end_score", [](const PreprocessReport& r) { return vector_to_array(r.end_score); },
          "(m,) consensus final-pose distance, m")
      .def_property_readonly(
          "kept", [](const PreprocessReport& r) { return indices_to_array(r.kept); },
          "input indices of the aligned demonstrations")
      .def_property_readonly(
          "dropped", [](const PreprocessReport& r) { return indices_to_array(r.dropped); },
          "input indices of the dropped demonstrations")
      .def_readonly("drop_reasons", &PreprocessReport::drop_reasons, "why each was dropped")
      .def_readonly("warnings", &PreprocessReport::warnings, "e.g. demos disagreeing at the seat")
      .def("__repr__", [](const PreprocessReport& r) {
        std::string keys;
        for (const auto k : r.keypoints) keys += (keys.empty() ? "" : ", ") + std::to_string(k);
        return "<gco.PreprocessReport " + std::to_string(r.raw_samples.size()) +
               " demos, key points [" + keys + "], reference " + std::to_string(r.reference) + ">";
      });

  py::class_<Preprocessed>(m, "Preprocessed", "Result of gco.preprocess: aligned set + report.")
      .def_readonly("aligned", &Preprocessed::aligned, "the gco.AlignedSet (m x n poses)")
      .def_readonly("report", &Preprocessed::report, "gco.PreprocessReport")
      .def_property_readonly(
          "positions", [](const Preprocessed& p) { return stack_to_array(p.aligned.positions, 3); },
          "(m, n, 3) aligned positions")
      .def_property_readonly(
          "orientations",
          [](const Preprocessed& p) { return stack_to_array(p.aligned.orientations, 4); },
          "(m, n, 4) aligned quaternions (x, y, z, w)")
      .def("__repr__", [](const Preprocessed& p) {
        return "<gco.Preprocessed " + std::to_string(p.aligned.demonstrations()) + " x " +
               std::to_string(p.aligned.samples()) + ", reference " +
               std::to_string(p.report.reference) + ">";
      });

  py::class_<Smoothed>(m, "Smoothed", "Result of gco.smooth: the demo and the strengths chosen.")
      .def_readonly("demo", &Smoothed::demo, "the smoothed gco.Demonstration")
      .def_readonly("strength_position", &Smoothed::strength_position, "GCV lambda, positions")
      .def_readonly("strength_orientation", &Smoothed::strength_orientation,
                    "GCV lambda, orientations")
      .def_readonly("rms_position", &Smoothed::rms_position, "rms removed, m")
      .def_readonly("rms_angle", &Smoothed::rms_angle, "rms removed, rad");
  m.def("smooth", &smooth, py::arg("demo"), py::arg("max_period") = 1.0,
        py::call_guard<py::gil_scoped_release>(),
        "Whittaker smoothing of positions and orientations, strength by GCV (see the C++ doc).");

  m.def(
      "rdp_keypoints",
      [](const Demonstration& demo, double eps_position, double eps_angle) {
        std::vector<Eigen::Index> keys;
        {
          py::gil_scoped_release release;
          keys = rdp_keypoints(demo, eps_position, eps_angle);
        }
        return indices_to_array(keys);
      },
      py::arg("demo"), py::arg("eps_position") = 1e-3, py::arg("eps_angle") = 0.01, R"doc(
Ramer-Douglas-Peucker key points on position AND orientation.

A sample survives when it departs from the chord between its kept neighbours by more than
``eps_position`` metres or ``eps_angle`` radians (the orientation chord is the slerp between the
chord's end orientations at the sample's projection parameter; the time fraction for chords no
longer than ``eps_position``), so an in-place tilt is kept.

Returns
-------
(K,) int64 array of ascending sample indices, first and last included.

Raises
------
ValueError
    on a negative or NaN tolerance.
)doc");

  m.def("remove_idle", &remove_idle, py::arg("demo"), py::arg("idle_position") = 1e-5,
        py::arg("idle_angle") = 1e-5, py::call_guard<py::gil_scoped_release>(), R"doc(
Removes idle runs: samples where neither position (> idle_position m) nor orientation
(> idle_angle rad) changed since the last kept sample. Keeps the first sample and at least 2.

Returns
-------
gco.Demonstration
)doc");

  m.def(
      "resample",
      [](const Demonstration& demo, Eigen::Index n, const py::handle& keypoints,
         double angle_scale) {
        const auto keys = indices_arg(keypoints, "keypoints");
        py::gil_scoped_release release;
        return resample(demo, n, keys, angle_scale);
      },
      py::arg("demo"), py::arg("n") = 1500, py::arg("keypoints") = py::none(),
      py::arg("angle_scale") = 0.1, R"doc(
Resamples to n samples uniformly by arc length in pose space (metres + angle_scale metres per
radian, so a pure rotation is not collapsed), keeping the key points as samples; positions and
time linear, orientations by slerp.

Parameters
----------
demo : gco.Demonstration
n : int, default 1500
keypoints : sequence of int, optional
    Sample indices to keep (e.g. from ``rdp_keypoints``); ends are always kept.
angle_scale : float, default 0.1

Raises
------
ValueError
    n outside [2, 10^6], n smaller than the number of key points, a key point out of range,
    non-integer key points, negative angle_scale.
)doc");

  m.def(
      "dtw",
      [](const py::handle& a, const py::handle& b, Eigen::Index band, double angle_scale) {
        const py::array arr = py::array::ensure(a);
        const bool poses = arr && arr.ndim() == 2 && arr.shape(1) == 7;
        const Eigen::MatrixXd ma = poses ? matrix_arg(a, "a", 7, true) : Eigen::MatrixXd(positions_arg(a, "a"));
        const Eigen::MatrixXd mb = poses ? matrix_arg(b, "b", 7, true) : Eigen::MatrixXd(positions_arg(b, "b"));
        DtwResult r;
        {
          py::gil_scoped_release release;
          r = poses ? dtw(ma.leftCols<3>(), ma.rightCols<4>(), mb.leftCols<3>(), mb.rightCols<4>(),
                          angle_scale, band)
                    : dtw(ma, mb, band);
        }
        py::array_t<std::int64_t> path({static_cast<py::ssize_t>(r.path.size()), py::ssize_t{2}});
        auto w = path.mutable_unchecked<2>();
        for (std::size_t k = 0; k < r.path.size(); ++k) {
          w(static_cast<py::ssize_t>(k), 0) = r.path[k].first;
          w(static_cast<py::ssize_t>(k), 1) = r.path[k].second;
        }
        return py::make_tuple(r.cost, path);
      },
      py::arg("a"), py::arg("b"), py::arg("band") = -1,
      py::arg("angle_scale") = PreprocessOptions{}.angle_scale, R"doc(
Exact dynamic time warping on positions or poses.

Local cost, summed along the path: |p_a - p_b| (Euclidean distance; dtaidistance and tslearn
instead take the root of the summed squared distances), plus angle_scale * angle(q_a, q_b) for
poses: orientation weighted as preprocessing weighs arc length (metres per radian).

Parameters
----------
a : (N, 3) positions or (N, 7) poses (x, y, z, qx, qy, qz, qw)
b : (M, 3) or (M, 7), as a
band : int, default -1
    Sakoe-Chiba half-width |i - j| <= max(band, |N - M|), at most 2**30; < 0 for none.
angle_scale : float, metres per radian (default PreprocessOptions().angle_scale); poses only

Returns
-------
cost : float
    Sum of local costs along the path.
path : (K, 2) int64 array
    Index pairs (i in a, j in b) from (0, 0) to (N - 1, M - 1).
)doc");

  m.def(
      "align",
      [](const py::handle& demos, AlignmentReference reference, Eigen::Index band) {
        const auto d = demos_arg(demos, "demos");
        std::vector<double> costs;
        Eigen::Index ref = 0;
        AlignedSet set;
        {
          py::gil_scoped_release release;
          set = align(d, reference, band, &costs, &ref);
        }
        return py::make_tuple(set, vector_to_array(costs), ref);
      },
      py::arg("demos"), py::arg("reference") = AlignmentReference::Medoid, py::arg("band") = -1,
      R"doc(
Aligns demonstrations that already have the same length n onto a reference by DTW.

For reference index j the path matches a run [lo, hi] of a demo's samples; the aligned sample is
the demo at fractional index (lo + hi) / 2 (positions linear, orientations slerp).

Returns
-------
aligned : gco.AlignedSet
costs : (m,) array, DTW cost of each demo to the reference
reference : int
)doc");

  m.def(
      "preprocess",
      [](const py::handle& demos, const py::object& options) {
        const auto d = demos_arg(demos, "demos");
        PreprocessOptions opt;
        if (!options.is_none()) {
          if (!py::isinstance<PreprocessOptions>(options)) {
            throw py::value_error("options must be a gco.PreprocessOptions or None");
          }
          opt = options.cast<PreprocessOptions>();
        }
        py::gil_scoped_release release;
        return preprocess(d, opt);
      },
      py::arg("demos"), py::arg("options") = py::none(), R"doc(
Step 1 of the paper: validate, remove idle runs, RDP key points (position and orientation),
resample to n by arc length keeping the key points, align all to the reference by DTW.

Parameters
----------
demos : sequence of gco.Demonstration
options : gco.PreprocessOptions, optional

Returns
-------
gco.Preprocessed
    ``.positions`` (m, n, 3), ``.orientations`` (m, n, 4), ``.aligned`` (gco.AlignedSet),
    ``.report`` (gco.PreprocessReport).

Raises
------
ValueError
    empty list, an invalid demonstration (the message names it), invalid options.
)doc");
}

}  // namespace gco::bindings
