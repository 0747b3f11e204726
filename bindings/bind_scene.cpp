#include "common.hpp"

namespace gco::bindings {

void bind_scene(py::module_& /*m*/) {}

}  // namespace gco::bindings
