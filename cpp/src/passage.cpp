#include "gco/passage.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gco {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("opening passage: ") + what +
                                " must be a finite number > 0, got " + std::to_string(v));
  }
}

}  // namespace

double slice_width(double thickness, double tilt, double layer) {
  require_positive(thickness, "thickness");
  if (!(tilt > 0.0 && tilt <= kHalfPi)) {
    throw std::invalid_argument("slice_width: tilt must be in (0, pi/2], got " + std::to_string(tilt));
  }
  if (!std::isfinite(layer) || layer < 0.0) {
    throw std::invalid_argument("slice_width: layer must be a finite number >= 0");
  }
  return thickness / std::sin(tilt) + layer * std::cos(tilt) / std::sin(tilt);
}

bool slice_fits(double chord, double width, double twist, const Eigen::Vector2d& opening) {
  require_positive(chord, "chord");
  require_positive(width, "width");
  require_positive(opening.x(), "opening (u)");
  require_positive(opening.y(), "opening (n)");
  if (!(std::abs(twist) <= kHalfPi)) {
    throw std::invalid_argument("slice_fits: |twist| must be <= pi/2");
  }
  const double c = std::abs(std::cos(twist)), s = std::abs(std::sin(twist));
  return chord * c + width * s <= opening.x() && chord * s + width * c <= opening.y();
}

double passage_height(double length, double thickness, double tee_depth, double tilt) {
  require_positive(length, "length");
  require_positive(thickness, "thickness");
  require_positive(tee_depth, "tee depth");
  if (!(tilt >= 0.0 && tilt <= kHalfPi)) {
    throw std::invalid_argument("passage_height: tilt must be in [0, pi/2]");
  }
  return tee_depth + length * std::sin(tilt) + thickness * std::cos(tilt);
}

double minimum_roll(double chord, double thickness, double opening) {
  require_positive(chord, "chord");
  require_positive(thickness, "thickness");
  require_positive(opening, "opening");
  if (chord <= opening) return 0.0;
  if (thickness > opening) {
    throw std::runtime_error("minimum_roll: a tile " + std::to_string(thickness) +
                             " m thick does not fit a " + std::to_string(opening) +
                             " m opening at any roll");
  }
  return std::atan2(thickness, chord) + std::acos(opening / std::hypot(chord, thickness));
}

double component_half_diagonal(const Eigen::Vector3d& size) {
  for (int i = 0; i < 3; ++i) require_positive(size[i], "box edge");
  return 0.5 * std::sqrt(size.x() * size.x() + size.y() * size.y() + size.z() * size.z());
}

Passage opening_passage(const Eigen::Vector3d& tile, const Eigen::Vector2d& opening,
                        double tee_depth, double twist) {
  require_positive(tile.x(), "chord");
  require_positive(tile.y(), "length");
  require_positive(tile.z(), "thickness");
  require_positive(tee_depth, "tee depth");
  auto fits = [&](double tilt) {
    return slice_fits(tile.x(), slice_width(tile.z(), tilt, tee_depth), twist, opening);
  };
  if (!fits(kHalfPi)) {
    throw std::runtime_error("opening passage: a " + std::to_string(tile.x()) +
                             " m chord twisted " + std::to_string(twist) +
                             " rad does not fit the opening at any tilt");
  }
  double lo = 0.0, hi = kHalfPi;  // fits(hi) holds; w(θ) → ∞ as θ → 0, so fits(lo) fails
  while (hi - lo > 1e-9) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? hi : lo) = mid;
  }
  return Passage{hi, passage_height(tile.y(), tile.z(), tee_depth, hi)};
}

}  // namespace gco
