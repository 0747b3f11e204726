#include "gco/types.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gco {

void Demonstration::validate() const {
  const Eigen::Index n = positions.rows();
  if (n < 2) {
    throw std::invalid_argument("demonstration has " + std::to_string(n) +
                                " samples; at least 2 are needed");
  }
  if (time.size() != n || orientations.rows() != n) {
    throw std::invalid_argument("demonstration lengths differ: " + std::to_string(time.size()) +
                                " times, " + std::to_string(n) + " positions, " +
                                std::to_string(orientations.rows()) + " orientations");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(time(i)) || !positions.row(i).allFinite() ||
        !orientations.row(i).allFinite()) {
      throw std::invalid_argument("demonstration sample " + std::to_string(i) +
                                  " has a non-finite value");
    }
    // Recorders round; anything further from unit norm than this is not a rotation.
    const double norm = orientations.row(i).norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      throw std::invalid_argument("demonstration sample " + std::to_string(i) +
                                  " has a quaternion of norm " + std::to_string(norm) +
                                  " (expected 1)");
    }
    if (i > 0 && !(time(i) > time(i - 1))) {
      throw std::invalid_argument("demonstration time does not increase at sample " +
                                  std::to_string(i));
    }
  }
}

}  // namespace gco
