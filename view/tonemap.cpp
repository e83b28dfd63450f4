#include "view/tonemap.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "radiosity/cie.hpp"

namespace relrad {

std::optional<Quantity> parse_quantity(std::string_view name) {
  if (name == "colour" || name == "color") return Quantity::Colour;
  if (name == "total") return Quantity::Total;
  return std::nullopt;
}

std::optional<ToneCurve> parse_tone_curve(std::string_view name) {
  if (name == "clamp") return ToneCurve::Clamp;
  if (name == "reinhard") return ToneCurve::Reinhard;
  if (name == "filmic") return ToneCurve::Filmic;
  return std::nullopt;
}

const char* to_string(Quantity q) { return q == Quantity::Colour ? "colour" : "total"; }

const char* to_string(ToneCurve t) {
  switch (t) {
    case ToneCurve::Clamp: return "clamp";
    case ToneCurve::Reinhard: return "reinhard";
    case ToneCurve::Filmic: return "filmic";
  }
  return "clamp";
}

double auto_exposure(const RenderedImage& image, Quantity quantity) {
  const size_t pixels = static_cast<size_t>(image.width) * image.height;
  double log_sum = 0.0;
  size_t count = 0;
  for (size_t p = 0; p < pixels; ++p) {
    double value = quantity == Quantity::Colour ? image.xyz[3 * p + 1] : image.total[p];
    if (value > 0.0 && std::isfinite(value)) {
      log_sum += std::log(value);
      ++count;
    }
  }
  if (count == 0) return 1.0;
  return 0.18 / std::exp(log_sum / count);
}

Eigen::Vector3d bring_into_gamut(const Eigen::Vector3d& rgb) {
  double lowest = rgb.minCoeff();
  if (lowest >= 0.0) return rgb;
  // Mix with the grey of equal luminance (sRGB luminance weights = the Y row of the matrix).
  double y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
  if (y <= 0.0) return Eigen::Vector3d::Zero();
  double t = y / (y - lowest);  // fraction of the colour kept: its minimum becomes 0
  return Eigen::Vector3d::Constant(y) + t * (rgb - Eigen::Vector3d::Constant(y));
}

Eigen::Vector3d pixel_linear_srgb(const RenderedImage& image, size_t p) {
  Eigen::Vector3d xyz(image.xyz[3 * p], image.xyz[3 * p + 1], image.xyz[3 * p + 2]);
  return xyz_to_linear_srgb(xyz);
}

namespace {

double curve(double x, ToneCurve c) {
  x = std::max(x, 0.0);
  switch (c) {
    case ToneCurve::Clamp: return std::min(x, 1.0);
    case ToneCurve::Reinhard: return x / (1.0 + x);
    case ToneCurve::Filmic: {
      double v = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
      return std::clamp(v, 0.0, 1.0);
    }
  }
  return std::min(x, 1.0);
}

std::uint8_t encode_srgb(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::lround(v * 255.0));
}

/// Exposure, tone curve and sRGB encoding of one display-linear-to-be colour.
std::array<std::uint8_t, 3> encode(const Eigen::Vector3d& absolute, const ToneSettings& s) {
  const Eigen::Vector3d rgb = absolute * s.exposure;
  return {encode_srgb(curve(rgb[0], s.curve)), encode_srgb(curve(rgb[1], s.curve)),
          encode_srgb(curve(rgb[2], s.curve))};
}

}  // namespace

std::array<std::uint8_t, 3> display_srgb(const Eigen::Vector3d& xyz, const ToneSettings& s) {
  return encode(bring_into_gamut(xyz_to_linear_srgb(xyz)), s);
}

std::vector<std::uint8_t> tone_map(const RenderedImage& image, const ToneSettings& s) {
  const size_t pixels = static_cast<size_t>(image.width) * image.height;
  std::vector<std::uint8_t> out(3 * pixels);
  for (size_t p = 0; p < pixels; ++p) {
    const std::array<std::uint8_t, 3> v =
        s.quantity == Quantity::Total
            ? encode(Eigen::Vector3d::Constant(image.total[p]), s)
            : display_srgb(Eigen::Vector3d(image.xyz[3 * p], image.xyz[3 * p + 1],
                                           image.xyz[3 * p + 2]), s);
    std::copy(v.begin(), v.end(), out.begin() + 3 * p);
  }
  return out;
}

}  // namespace relrad
