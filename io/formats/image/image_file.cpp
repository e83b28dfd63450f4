#include "io/formats/image/image_file.hpp"

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

#include "io/guards/atomic_file.hpp"

namespace relrad {

namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void write_pixels(const std::filesystem::path& file, OIIO::ImageSpec spec, OIIO::TypeDesc type,
                  const void* pixels) {
  write_file_atomically(file, [&](const std::filesystem::path& temporary) {
    auto out = OIIO::ImageOutput::create(temporary.string());
    if (!out) throw OutputError(file.string() + ": cannot write images of this type: " + OIIO::geterror());
    if (!out->open(temporary.string(), spec) || !out->write_image(type, pixels) || !out->close())
      throw OutputError(file.string() + ": " + out->geterror());
  });
}

std::string wavelength_channel(double nm) {
  char name[64];
  std::snprintf(name, sizeof name, "spectral.%gnm", nm);
  return name;
}

}  // namespace

bool is_image_path(const std::filesystem::path& file) {
  std::string ext = lower_extension(file);
  return ext == ".exr" || ext == ".png";
}

void write_exr(const std::filesystem::path& file, const RenderedImage& image,
               const ImageMetadata& metadata) {
  const size_t pixels = static_cast<size_t>(image.width) * image.height;
  const size_t extra = image.spectral_nm.size();
  const int channels = static_cast<int>(7 + extra);
  std::vector<float> data(pixels * channels);
  for (size_t p = 0; p < pixels; ++p) {
    float* px = &data[p * channels];
    Eigen::Vector3d rgb = pixel_linear_srgb(image, p);
    for (int c = 0; c < 3; ++c) px[c] = static_cast<float>(rgb[c]);
    for (int c = 0; c < 3; ++c) px[3 + c] = image.xyz[3 * p + c];
    px[6] = image.total[p];
    for (size_t k = 0; k < extra; ++k) px[7 + k] = image.spectral[extra * p + k];
  }
  OIIO::ImageSpec spec(image.width, image.height, channels, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "X", "Y", "Z", "L"};
  for (double nm : image.spectral_nm) spec.channelnames.push_back(wavelength_channel(nm));
  spec.attribute("compression", "zip");
  // OpenImageIO stamps EXR files with the current time (capDate) unless DateTime is given; a
  // fixed one keeps the same render bitwise identical across runs (issue 7). "0000" would be
  // rejected by readers: the Unix epoch it is.
  spec.attribute("DateTime", "1970:01:01 00:00:00");
  spec.attribute("relrad:units:RGB", "linear sRGB (D65), scaled so that luminance is in cd m^-2");
  spec.attribute("relrad:units:XYZ", "CIE 1931 XYZ, Y = luminance in cd m^-2");
  spec.attribute("relrad:units:L", "total radiance over all wavelengths, W m^-2 sr^-1");
  if (extra) spec.attribute("relrad:units:spectral", "spectral radiance, W m^-2 sr^-1 nm^-1");
  for (const auto& [name, value] : metadata) spec.attribute("relrad:" + name, value);
  write_pixels(file, spec, OIIO::TypeDesc::FLOAT, data.data());
}

void write_png(const std::filesystem::path& file, const RenderedImage& image,
               const ToneSettings& settings, const ImageMetadata& metadata) {
  std::vector<std::uint8_t> data = tone_map(image, settings);
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  spec.attribute("relrad:quantity", to_string(settings.quantity));
  spec.attribute("relrad:tone_curve", to_string(settings.curve));
  spec.attribute("relrad:exposure", nlohmann::json(settings.exposure).dump() +
                                        (settings.quantity == Quantity::Colour
                                             ? " per cd m^-2" : " per W m^-2 sr^-1"));
  for (const auto& [name, value] : metadata) spec.attribute("relrad:" + name, value);
  write_pixels(file, spec, OIIO::TypeDesc::UINT8, data.data());
}

void write_image(const std::filesystem::path& file, const RenderedImage& image,
                 const ToneSettings& settings, const ImageMetadata& metadata) {
  std::string ext = lower_extension(file);
  if (ext == ".exr")
    write_exr(file, image, metadata);
  else if (ext == ".png")
    write_png(file, image, settings, metadata);
  else
    throw OutputError(file.string() + ": unknown image type \"" + ext + "\" (use .exr or .png)");
}

}  // namespace relrad
