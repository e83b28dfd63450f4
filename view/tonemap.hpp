// From absolute observed quantities to display values: exposure, tone curve, gamut, sRGB.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "view/renderer.hpp"

namespace relrad {

/// Which picture to make of a RenderedImage: colour (XYZ -> sRGB) or the grey total radiance.
enum class Quantity { Colour, Total };
/// clamp: linear, clipped at 1; reinhard: x / (1 + x) per channel, on luminance-scaled colour;
/// filmic: the ACES fit of Narkowicz (2015), per channel.
enum class ToneCurve { Clamp, Reinhard, Filmic };

std::optional<Quantity> parse_quantity(std::string_view name);
std::optional<ToneCurve> parse_tone_curve(std::string_view name);
const char* to_string(Quantity q);
const char* to_string(ToneCurve t);

/// Display settings. exposure multiplies the absolute quantity (cd m^-2 for colour,
/// W m^-2 sr^-1 for total) into display-linear units where 1 is white.
struct ToneSettings {
  Quantity quantity = Quantity::Colour;
  ToneCurve curve = ToneCurve::Clamp;
  double exposure = 1.0;
};

/// The exposure that maps the image's log-average (key) of luminance or total radiance to 0.18
/// (Reinhard et al. 2002): computed from the same view at beta = 0, it keeps the moving view's
/// brightening visible. Pixels with zero value are left out; an all-black image gives 1.
double auto_exposure(const RenderedImage& image, Quantity quantity);

/// Linear sRGB of one pixel in absolute units (the XYZ -> sRGB matrix applied to XYZ, Y in
/// cd m^-2). Out-of-gamut colours (a negative component) are desaturated toward the grey of
/// the same luminance until the smallest component is 0, so luminance is kept and hue nearly so.
Eigen::Vector3d pixel_linear_srgb(const RenderedImage& image, size_t pixel);
Eigen::Vector3d bring_into_gamut(const Eigen::Vector3d& linear_srgb);

/// The 8-bit sRGB display colour (R, G, B) of one absolute colour (CIE XYZ, Y in cd m^-2) under
/// settings' exposure and curve, whatever settings.quantity: what tone_map gives a colour pixel
/// of that XYZ. The display arrays of the .vtp files use it, so ParaView shows the PNG's colours.
std::array<std::uint8_t, 3> display_srgb(const Eigen::Vector3d& xyz, const ToneSettings& settings);

/// 8-bit sRGB (IEC 61966-2-1 transfer curve), 3 channels per pixel, row-major from top-left.
std::vector<std::uint8_t> tone_map(const RenderedImage& image, const ToneSettings& settings);

}  // namespace relrad
