#include "common.hpp"

namespace gco::bindings {

void bind_preprocessing(py::module_& /*m*/) {}

}  // namespace gco::bindings
