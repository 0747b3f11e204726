#include "common.hpp"

namespace gco::bindings {

void bind_planner(py::module_& /*m*/) {}

}  // namespace gco::bindings
