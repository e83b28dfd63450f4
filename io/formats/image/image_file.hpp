// Writing rendered images: OpenEXR (absolute, linear, float) and PNG (8-bit sRGB) via OpenImageIO.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "view/camera.hpp"
#include "view/renderer.hpp"
#include "view/tonemap.hpp"

namespace relrad {

/// Name-value pairs stored in the image header (EXR attributes, PNG text chunks).
using ImageMetadata = std::vector<std::pair<std::string, std::string>>;

/// OpenEXR, 32-bit float, linear, absolute units: R, G, B (linear sRGB, scaled so that the
/// luminance is in cd m^-2; out-of-gamut colours keep their negative components), X, Y, Z (Y in
/// cd m^-2), L (total radiance, W m^-2 sr^-1) and one channel per observed wavelength in the
/// spectral layout of Fichet et al. (JCGT 2021) as pbrt-v4 writes it, "S0.<nm with 3 decimals,
/// comma for the point>nm" (W m^-2 sr^-1 nm^-1), with spectralLayoutVersion and emissiveUnits.
/// Standard attributes: chromaticities (sRGB, D65), whiteLuminance (1 cd m^-2),
/// worldToCamera and worldToNDC (m44f, pbrt-v4's convention) of camera; typed relrad:
/// attributes of the observer (position_m, beta, look_at_m if given, forward, up: v3f; speed,
/// gamma, time_s, vertical_fov_deg: float; samples_per_pixel: int). metadata is written as relrad:<name>
/// strings, except its observer:* entries, which the typed attributes replace. No capture date,
/// so the same render gives the same bytes. Written atomically.
void write_exr(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
               const ImageMetadata& metadata);

/// 8-bit sRGB PNG through tone_map(settings); settings are recorded in the metadata.
void write_png(const std::filesystem::path& file, const RenderedImage& image,
               const ToneSettings& settings, const ImageMetadata& metadata);

/// write_exr or write_png by the file's extension (.exr, .png); other extensions throw.
void write_image(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
                 const ToneSettings& settings, const ImageMetadata& metadata);

/// Whether the extension names a format write_image knows.
bool is_image_path(const std::filesystem::path& file);

/// Whether the image writer module (librelrad_image.so) is loaded in this process yet: its
/// libraries then count in the process's resident memory already.
bool image_writer_loaded();

}  // namespace relrad
