#include "view/pixel_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "view/hash_rng.hpp"

namespace relrad {

namespace {

// Kensler's hash-based permutation of {0, ..., length - 1}: element i of permutation `pattern`.
// Cycle-walking keeps it a bijection for lengths that are not powers of two.
std::uint32_t permute(std::uint32_t i, std::uint32_t length, std::uint32_t pattern) {
  std::uint32_t w = length - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= pattern;
    i *= 0xe170893du;
    i ^= pattern >> 16;
    i ^= (i & w) >> 4;
    i ^= pattern >> 8;
    i *= 0x0929eb3fu;
    i ^= pattern >> 23;
    i ^= (i & w) >> 1;
    i *= 1u | pattern >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
  } while (i >= length);
  return (i + pattern) % length;
}

}  // namespace

PixelSampler::PixelSampler(int samples_per_pixel, std::uint64_t seed)
    : m_samples(samples_per_pixel), m_seed(seed) {
  if (samples_per_pixel < 1) throw std::invalid_argument("PixelSampler: samples_per_pixel < 1");
  m_columns = static_cast<int>(std::sqrt(static_cast<double>(samples_per_pixel)));
  while ((m_columns + 1) * (m_columns + 1) <= samples_per_pixel) ++m_columns;  // exact floor
  m_rows = (samples_per_pixel + m_columns - 1) / m_columns;
}

Eigen::Vector2d PixelSampler::offset(std::uint64_t pixel, int sample) const {
  if (sample < 0 || sample >= m_samples) throw std::out_of_range("PixelSampler: sample index");
  if (m_samples == 1)  // the general formula below with every permutation of one element
    return {std::min(unit_double(hash_keys(m_seed, pixel, 0, 1)), 1.0 - 0x1.0p-53),
            std::min(unit_double(hash_keys(m_seed, pixel, 0, 2)), 1.0 - 0x1.0p-53)};
  const auto pattern = static_cast<std::uint32_t>(hash_keys(m_seed, pixel));
  const auto n = static_cast<std::uint32_t>(m_samples);
  const auto m = static_cast<std::uint32_t>(m_columns);
  const auto rows = static_cast<std::uint32_t>(m_rows);
  const std::uint32_t s = permute(static_cast<std::uint32_t>(sample), n, pattern * 0x51633e2du);
  const std::uint32_t sx = permute(s % m, m, pattern * 0x68bc21ebu);
  const std::uint32_t sy = permute(s / m, rows, pattern * 0x02e5be93u);
  const double jx = unit_double(hash_keys(m_seed, pixel, s, 1));
  const double jy = unit_double(hash_keys(m_seed, pixel, s, 2));
  // Adding a jitter just below 1 to the last stratum can round up to 1: keep the result in [0, 1).
  constexpr double below_one = 1.0 - 0x1.0p-53;
  return {std::min((sx + (sy + jx) / rows) / m, below_one), std::min((s + jy) / n, below_one)};
}

}  // namespace relrad
