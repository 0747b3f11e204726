#include "common.hpp"

namespace gco::bindings {

void bind_orientation(py::module_& /*m*/) {}

}  // namespace gco::bindings
