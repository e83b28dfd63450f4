// The angle between two directions from its sine and cosine parts, in the inner loop of the
// contour form factor: glibc's atan2 was a fifth of the classroom's solve time, and this costs
// one division and a dozen multiply-adds for nearly the same accuracy (within 3 ulp of
// std::atan2, tests/radiosity/test_angle.cpp).
#pragma once

#include <cmath>

namespace relrad {

/// atan2(y, x) for y >= 0, finite x and y: the angle in [0, pi] radians of the direction
/// (x, y) from the +x axis; 0 for (0, 0). The octant rotation leaves |u| <= tan(pi/8), where
/// atan(u) / u is a polynomial in u^2 (Chebyshev fit of degree 10 on [0, tan^2(pi/8)], maximal
/// relative error 3.5e-17, below half an ulp).
inline double angle_atan2(double y, double x) {
  constexpr double tan_pi_8 = 0.41421356237309503;
  constexpr double quarter_pi = 0.78539816339744831;
  const double ax = std::abs(x);
  double u = 0.0;
  int octant = 0;  // the angle is octant * pi/4 + atan(u)
  if (y <= tan_pi_8 * ax) {
    if (ax == 0.0) return 0.0;  // y is 0 too
    u = y / x;
    octant = x > 0.0 ? 0 : 4;
  } else if (ax <= tan_pi_8 * y) {
    u = -x / y;
    octant = 2;
  } else if (x > 0.0) {
    u = (y - x) / (y + x);
    octant = 1;
  } else {
    u = -(x + y) / (y - x);
    octant = 3;
  }
  constexpr double c[] = {0.021133752033748364, -0.04347919839046537, 0.0568830340363325,
                          -0.066402251735395,   0.07689952488233016,  -0.09090773003240828,
                          0.11111106177375227,  -0.14285714180900647, 0.19999999998854168,
                          -0.33333333333328435};
  const double z = u * u;
  double p = c[0];
  for (int k = 1; k < 10; ++k) p = p * z + c[k];
  // atan(u) = u + u z p: the leading term kept apart, so its rounding is that of u alone.
  const double atan_u = u + u * z * p;
  return octant == 0 ? atan_u : octant * quarter_pi + atan_u;
}

}  // namespace relrad
