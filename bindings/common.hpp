#pragma once
// Helpers every bind_<area>.cpp shares: numpy arguments checked with a ValueError that names
// the argument (pybind11's own Eigen casters would raise an anonymous TypeError instead).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <gco/types.hpp>

#include <string>
#include <vector>

namespace gco::bindings {

namespace py = pybind11;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Any array-like → C-contiguous float64 array of any shape. The one gate every array argument
/// passes: complex, bool, object and string dtypes are rejected (a force-cast would drop an
/// imaginary part or read True as 1); the caller checks shape and finiteness.
py::array_t<double, py::array::c_style | py::array::forcecast> float_array_arg(
    const py::handle& obj, const std::string& name);

/// Any array-like → float64 matrix with `cols` columns (cols < 0: any). A 1-D input of length
/// `cols` is taken as one row when `allow_single_row`. Rejects wrong shapes and non-finite values.
Eigen::MatrixXd matrix_arg(const py::handle& obj, const std::string& name, Eigen::Index cols,
                           bool allow_single_row = false, bool allow_empty = false);

/// Any array-like → float64 vector (size < 0: any length); rejects non-finite values.
Eigen::VectorXd vector_arg(const py::handle& obj, const std::string& name, Eigen::Index size = -1);

/// n × 4 quaternions (x, y, z, w), each within `tolerance` of unit norm.
Quaternions quaternions_arg(const py::handle& obj, const std::string& name,
                            double tolerance = 1e-5);

/// n × 3 positions.
Positions positions_arg(const py::handle& obj, const std::string& name);

/// A pose as 7 numbers (x, y, z, qx, qy, qz, qw); the quaternion must be unit.
Pose pose_arg(const py::handle& obj, const std::string& name, double tolerance = 1e-5);

/// n × 7 poses.
std::vector<Pose> poses_arg(const py::handle& obj, const std::string& name,
                            double tolerance = 1e-5);

/// Poses → n × 7 array (x, y, z, qx, qy, qz, qw).
py::array_t<double> poses_to_array(const std::vector<Pose>& poses);
py::array_t<double> pose_to_array(const Pose& pose);

/// An options struct from keyword arguments, each set through its bound attribute, so every
/// default and every range check is the one of the C++ struct and its binding (none written
/// twice); ValueError for a keyword that is no option.
template <typename Options>
Options options_from_kwargs(const py::kwargs& kwargs, const char* name) {
  py::object self = py::cast(Options{});
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (key.rfind("_", 0) == 0 || !py::hasattr(self, key.c_str())) {
      throw py::value_error(std::string(name) + " has no option '" + key + "'");
    }
    self.attr(key.c_str()) = item.second;
  }
  auto options = self.cast<Options>();
  options.check();  // the ranges live in C++, so a bad option fails where it is made
  return options;
}

/// Area registration, one per bind_<area>.cpp.
void bind_types(py::module_& m);
void bind_robot(py::module_& m);
void bind_preprocessing(py::module_& m);
void bind_cylinder(py::module_& m);
void bind_orientation(py::module_& m);
void bind_scene(py::module_& m);
void bind_volume(py::module_& m);
void bind_planner(py::module_& m);
void bind_passage(py::module_& m);
void bind_transfer(py::module_& m);
void bind_files(py::module_& m);

}  // namespace gco::bindings
