#include "common.hpp"

namespace gco::bindings {

void bind_cylinder(py::module_& /*m*/) {}

}  // namespace gco::bindings
