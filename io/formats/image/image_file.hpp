// Writing rendered images: OpenEXR (absolute, linear, float) and PNG (8-bit sRGB) via OpenImageIO.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "view/renderer.hpp"
#include "view/tonemap.hpp"

namespace relrad {

/// Name-value pairs stored in the image header (EXR attributes, PNG text chunks).
using ImageMetadata = std::vector<std::pair<std::string, std::string>>;

/// OpenEXR, 32-bit float, linear, absolute units: R, G, B (linear sRGB, scaled so that the
/// luminance is in cd m^-2), X, Y, Z (Y in cd m^-2), L (total radiance, W m^-2 sr^-1) and one
/// channel per observed wavelength, "spectral.<nm>nm" (W m^-2 sr^-1 nm^-1). Written atomically.
void write_exr(const std::filesystem::path& file, const RenderedImage& image,
               const ImageMetadata& metadata);

/// 8-bit sRGB PNG through tone_map(settings); settings are recorded in the metadata.
void write_png(const std::filesystem::path& file, const RenderedImage& image,
               const ToneSettings& settings, const ImageMetadata& metadata);

/// write_exr or write_png by the file's extension (.exr, .png); other extensions throw.
void write_image(const std::filesystem::path& file, const RenderedImage& image,
                 const ToneSettings& settings, const ImageMetadata& metadata);

/// Whether the extension names a format write_image knows.
bool is_image_path(const std::filesystem::path& file);

}  // namespace relrad
