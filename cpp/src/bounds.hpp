#pragma once
// Private: the one range check of counts, sizes, resolutions and indices. Every public entry
// point that allocates or loops by a number it is given checks it here first, before anything
// is allocated, with one message format:
//   "<what> must be in [lo, hi], got <value>"
// e.g. "orientation_profile: n must be in [1, 1000000], got 2147483648". The options structs
// (options.cpp) name their fields "Owner.field" through the same function. The limits
// themselves are public constants, documented where the function is declared.

#include <sstream>
#include <stdexcept>
#include <string>

namespace gco::detail {

/// Throws std::invalid_argument "<what> must be in [lo, hi], got <got>".
template <typename T>
[[noreturn]] void out_of_range(const std::string& what, T lo, T hi, T got) {
  std::ostringstream s;
  s << what << " must be in [" << lo << ", " << hi << "], got " << got;
  throw std::invalid_argument(s.str());
}

/// Throws as out_of_range("<function>: <argument>", ...) unless lo <= value <= hi (NaN is
/// outside every range). `function` and `argument` are only read on failure.
template <typename T>
void check_range(const char* function, const char* argument, T value, T lo, T hi) {
  if (!(value >= lo && value <= hi)) {
    out_of_range(std::string(function) + ": " + argument, lo, hi, value);
  }
}

/// For limits where a negative value means "none" (a DTW band): throws std::invalid_argument
/// "<what> must be < 0 (none) or in [0, hi], got <value>" when value > hi.
template <typename T>
void check_optional_range(const std::string& what, T value, T hi) {
  if (value > hi) {
    std::ostringstream s;
    s << what << " must be < 0 (none) or in [0, " << hi << "], got " << value;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace gco::detail
