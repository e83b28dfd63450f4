// angle_atan2 against the C library's atan2 (correctly rounded in glibc to well under 1 ulp):
// the contour form factor's accuracy rests on it.
#include "radiosity/angle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace relrad {
namespace {

// Distance in units in the last place of the reference (doubles of one sign are ordered like
// their bit patterns).
double ulps(double value, double reference) {
  return std::abs(value - reference) / (std::nextafter(reference, INFINITY) - reference);
}

TEST(Angle, WithinThreeUlpOfAtan2OverTheHalfPlane) {
  // Directions at 2 million angles over [0, pi] and lengths from 1e-30 to 1e30 m: every octant
  // and both sides of each octant edge (the fit's interval ends there). 3 ulp: just above
  // pi/8 the angle is pi/4 + atan(u) with u near -tan(pi/8), so the half ulp of pi/4 and the
  // roundings of u's rotation count double in the result, which is half as large (measured
  // there: 3; 2 in octant 0; 1 elsewhere).
  double worst = 0.0;
  std::uint64_t state = 12345;
  for (int k = 0; k < 2000000; ++k) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double t = static_cast<double>(state >> 11) * 0x1.0p-53;
    const double angle = std::numbers::pi * (k + t) / 2000000;
    const double length = std::pow(10.0, 60.0 * t - 30.0);
    const double x = length * std::cos(angle), y = std::abs(length * std::sin(angle));
    worst = std::max(worst, ulps(angle_atan2(y, x), std::atan2(y, x)));
  }
  EXPECT_LE(worst, 3.0);
}

TEST(Angle, SmallAnglesKeepTheirRelativeAccuracy) {
  // A far source sees its edges under tiny angles: atan(y/x) ~ y/x, relative error ~1e-16.
  for (double y = 1e-300; y < 1e-3; y *= 7.0) {
    EXPECT_LE(ulps(angle_atan2(y, 1.0), std::atan2(y, 1.0)), 2.0) << y;
    EXPECT_LE(ulps(angle_atan2(y, -1.0), std::atan2(y, -1.0)), 2.0) << y;
  }
}

TEST(Angle, AxesAndOctantEdges) {
  EXPECT_EQ(angle_atan2(0.0, 0.0), 0.0);
  EXPECT_EQ(angle_atan2(0.0, 2.0), 0.0);
  EXPECT_EQ(angle_atan2(0.0, -2.0), std::numbers::pi);
  EXPECT_DOUBLE_EQ(angle_atan2(3.0, 0.0), std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(angle_atan2(1.0, 1.0), std::numbers::pi / 4);
  EXPECT_DOUBLE_EQ(angle_atan2(1.0, -1.0), 3 * std::numbers::pi / 4);
  const double t = std::tan(std::numbers::pi / 8);
  for (double x : {1.0, -1.0}) {
    for (double y : {std::nextafter(t, 0.0), t, std::nextafter(t, 1.0)}) {
      EXPECT_LE(ulps(angle_atan2(y, x), std::atan2(y, x)), 2.0) << x << " " << y;
      EXPECT_LE(ulps(angle_atan2(1.0, x * y), std::atan2(1.0, x * y)), 2.0) << x << " " << y;
    }
  }
}

}  // namespace
}  // namespace relrad
