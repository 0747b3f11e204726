#include "common.hpp"

namespace gco::bindings {

void bind_robot(py::module_& /*m*/) {}

}  // namespace gco::bindings
