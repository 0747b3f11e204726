#include "common.hpp"

namespace gco::bindings {

void bind_volume(py::module_& /*m*/) {}

}  // namespace gco::bindings
