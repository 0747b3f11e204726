#include "common.hpp"

#include <cmath>

namespace gco::bindings {

namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (i + 1 < a.ndim() || a.ndim() == 1) s += ",";
    if (i + 1 < a.ndim()) s += " ";
  }
  return s + ")";
}

}  // namespace

py::array_t<double, py::array::c_style | py::array::forcecast> float_array_arg(
    const py::handle& obj, const std::string& name) {
  if (obj.is_none()) throw py::value_error(name + " must be an array, not None");
  // First without a cast, to see the dtype: a force-cast would drop an imaginary part, read
  // True as 1 and call float() on arbitrary objects.
  py::array raw;
  try {
    raw = py::array::ensure(obj);  // a null handle (not an exception) when conversion fails
  } catch (const py::error_already_set&) {
  }
  if (!raw) throw py::value_error(name + " must be an array of numbers");
  const char kind = raw.dtype().kind();
  if (kind == 'c') throw py::value_error(name + " must be real, got a complex array");
  if (kind == 'b') throw py::value_error(name + " must be numbers, got a bool array");
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(name + " must be an array of real numbers, got dtype " +
                          std::string(py::str(raw.dtype())));
  }
  try {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(raw);
    if (a) return a;
  } catch (const py::error_already_set&) {
  }
  throw py::value_error(name + " must be an array of numbers");
}

Eigen::MatrixXd matrix_arg(const py::handle& obj, const std::string& name, Eigen::Index cols,
                           bool allow_single_row, bool allow_empty) {
  auto a = float_array_arg(obj, name);
  if (!a) throw py::value_error(name + " must be an array of numbers");
  const std::string want = cols < 0 ? "(N, M)" : "(N, " + std::to_string(cols) + ")";
  Eigen::Index rows = 0, ncols = 0;
  if (a.ndim() == 2) {
    rows = a.shape(0);
    ncols = a.shape(1);
  } else if (a.ndim() == 1 && allow_single_row) {
    rows = 1;
    ncols = a.shape(0);
  } else {
    throw py::value_error(name + " must have shape " + want + ", got " + shape_of(a));
  }
  if (cols >= 0 && ncols != cols) {
    throw py::value_error(name + " must have shape " + want + ", got " + shape_of(a));
  }
  if (rows == 0 && !allow_empty) throw py::value_error(name + " is empty");
  Eigen::MatrixXd out(rows, ncols);
  const double* data = a.data();
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < ncols; ++c) {
      const double v = data[r * ncols + c];
      if (!std::isfinite(v)) {
        throw py::value_error(name + " has a non-finite value at row " + std::to_string(r) +
                              ", column " + std::to_string(c));
      }
      out(r, c) = v;
    }
  }
  return out;
}

Eigen::VectorXd vector_arg(const py::handle& obj, const std::string& name, Eigen::Index size) {
  auto a = float_array_arg(obj, name);
  if (a.ndim() != 1) {
    throw py::value_error(name + " must be 1-D" +
                          (size >= 0 ? " of length " + std::to_string(size) : std::string()) +
                          ", got shape " + shape_of(a));
  }
  if (size >= 0 && a.shape(0) != size) {
    throw py::value_error(name + " must have length " + std::to_string(size) + ", got " +
                          std::to_string(a.shape(0)));
  }
  Eigen::VectorXd out(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    if (!std::isfinite(a.data()[i])) {
      throw py::value_error(name + " has a non-finite value at index " + std::to_string(i));
    }
    out(i) = a.data()[i];
  }
  return out;
}

Quaternions quaternions_arg(const py::handle& obj, const std::string& name, double tolerance) {
  Quaternions q = matrix_arg(obj, name, 4, true);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const double norm = q.row(i).norm();
    if (std::abs(norm - 1.0) > tolerance) {
      throw py::value_error(name + " row " + std::to_string(i) + " is not a unit quaternion (norm " +
                            std::to_string(norm) + ")");
    }
    q.row(i) /= norm;
  }
  return q;
}

Positions positions_arg(const py::handle& obj, const std::string& name) {
  return matrix_arg(obj, name, 3, true);
}

std::vector<Pose> poses_arg(const py::handle& obj, const std::string& name, double tolerance) {
  const Eigen::MatrixXd a = matrix_arg(obj, name, 7, true);
  std::vector<Pose> poses(static_cast<std::size_t>(a.rows()));
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const Eigen::Vector4d q = a.row(i).tail<4>().transpose();
    if (std::abs(q.norm() - 1.0) > tolerance) {
      throw py::value_error(name + " row " + std::to_string(i) +
                            " has a non-unit quaternion (norm " + std::to_string(q.norm()) + ")");
    }
    auto& p = poses[static_cast<std::size_t>(i)];
    p.position = a.row(i).head<3>().transpose();
    p.orientation = Eigen::Quaterniond(q(3), q(0), q(1), q(2)).normalized();
  }
  return poses;
}

Pose pose_arg(const py::handle& obj, const std::string& name, double tolerance) {
  auto a = float_array_arg(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 7) {
    throw py::value_error(name + " must be 7 numbers (x, y, z, qx, qy, qz, qw), got shape " +
                          shape_of(a));
  }
  return poses_arg(obj, name, tolerance).front();
}

py::array_t<double> poses_to_array(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{7}});
  auto r = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& p = poses[i];
    const auto k = static_cast<py::ssize_t>(i);
    for (int c = 0; c < 3; ++c) r(k, c) = p.position(c);
    r(k, 3) = p.orientation.x();
    r(k, 4) = p.orientation.y();
    r(k, 5) = p.orientation.z();
    r(k, 6) = p.orientation.w();
  }
  return out;
}

py::array_t<double> pose_to_array(const Pose& pose) {
  auto a = poses_to_array({pose});
  return a.reshape({7});
}

}  // namespace gco::bindings
