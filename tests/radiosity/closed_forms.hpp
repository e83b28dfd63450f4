// Closed-form form factors for the solver tests: references that share no code with the
// solver's quadrature (radiosity/form_factor.cpp).
#pragma once

#include <cmath>
#include <numbers>

namespace relrad::test {

/// Form factor from a point at height h (m) above one corner of an a x b rectangle (m) in a
/// parallel plane, facing it (the classic closed form, e.g. Howell's catalogue, case B-3).
inline double corner_form_factor(double a, double b, double h) {
  const double x = a / h, y = b / h;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2 * std::numbers::pi);
}

/// From a point at (px, py) and height h facing the parallel plane of the rectangle
/// [x0, x1] x [y0, y1] (m), by superposition of corner rectangles (signed extents).
inline double rectangle_form_factor(double px, double py, double h, double x0, double x1,
                                    double y0, double y1) {
  const auto signed_corner = [h](double a, double b) {
    return (a < 0) != (b < 0) ? -corner_form_factor(std::abs(a), std::abs(b), h)
                              : corner_form_factor(std::abs(a), std::abs(b), h);
  };
  return signed_corner(x1 - px, y1 - py) - signed_corner(x0 - px, y1 - py) -
         signed_corner(x1 - px, y0 - py) + signed_corner(x0 - px, y0 - py);
}

}  // namespace relrad::test
