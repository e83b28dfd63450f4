// Stratified sample positions inside a pixel.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace relrad {

/// Correlated multi-jittered sampling (Kensler 2013, "Correlated Multi-Jittered Sampling"):
/// the n samples of a pixel are jittered in an m x ceil(n / m) grid, m = floor(sqrt(n)), and
/// also stratified in each axis alone (x in m * ceil(n / m) strata, y in n strata), for any n.
/// Each sample is a pure function of (seed, pixel, sample): no state, no thread dependence.
class PixelSampler {
 public:
  /// samples_per_pixel >= 1.
  PixelSampler(int samples_per_pixel, std::uint64_t seed);

  int samples_per_pixel() const { return m_samples; }
  std::uint64_t seed() const { return m_seed; }
  /// Offset of sample `sample` (0 <= sample < samples_per_pixel) within pixel `pixel` (any
  /// index unique per pixel, e.g. y * width + x), in [0, 1)^2.
  Eigen::Vector2d offset(std::uint64_t pixel, int sample) const;

 private:
  int m_samples;
  int m_columns;  // m
  int m_rows;     // ceil(n / m)
  std::uint64_t m_seed;
};

}  // namespace relrad
