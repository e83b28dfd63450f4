#include "io/formats/image/image_file.hpp"

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include <Eigen/Core>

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

/// A spectral channel as pbrt-v4's spectral film names it, after Fichet, Pacanowski and Wilkie
/// (JCGT 10(3), 2021): "S0." (Stokes component 0: unpolarised emissive), the wavelength with
/// three decimals and a comma for the decimal point (OpenEXR keeps '.' for layers), "nm".
std::string wavelength_channel(double nm) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3fnm", nm);
  std::string name = std::string("S0.") + text;
  std::replace(name.begin() + 3, name.end(), '.', ',');
  return name;
}

using Matrix4 = Eigen::Matrix4d;

/// pbrt-v4's camera space: x toward the image's right, y up, z forward (a left-handed frame,
/// since relrad's axes are right-handed). Rows are the camera basis in the observer frame S'
/// (whose axes are the scene's for a pure boost), then the observer moved to the origin.
Matrix4 world_to_camera(const Camera& camera) {
  Matrix4 m = Matrix4::Identity();
  m.block<1, 3>(0, 0) = camera.right().transpose();
  m.block<1, 3>(1, 0) = camera.up().transpose();
  m.block<1, 3>(2, 0) = camera.forward().transpose();
  m.block<3, 1>(0, 3) = -m.block<3, 3>(0, 0) * camera.spec().position_m;
  return m;
}

/// pbrt-v4's ProjectiveCamera::InitMetadata: NDC = Translate(0.5, 0.5, 0.5) Scale(0.5, 0.5, 0.5)
/// screenFromCamera cameraFromWorld, with PerspectiveCamera's screenFromCamera =
/// Perspective(fov, 1e-2, 1000): fov spans the shorter image side, so the screen is [-1, 1] on
/// that side and NDC y grows upward (pbrt's convention, not OpenEXR's y-down NDC).
Matrix4 world_to_ndc(const Camera& camera) {
  const CameraSpec& s = camera.spec();
  const double near_m = 1e-2, far_m = 1000.0;
  const double tan_half_vertical = std::tan(0.5 * s.vertical_fov_deg * std::numbers::pi / 180.0);
  const double tan_half_short = tan_half_vertical * std::min(1.0, double(s.width) / s.height);
  Matrix4 perspective = Matrix4::Zero();
  perspective(0, 0) = perspective(1, 1) = 1.0 / tan_half_short;
  perspective(2, 2) = far_m / (far_m - near_m);
  perspective(2, 3) = -far_m * near_m / (far_m - near_m);
  perspective(3, 2) = 1.0;
  Matrix4 to_ndc = Matrix4::Identity();
  to_ndc.diagonal().head<3>().setConstant(0.5);
  to_ndc.block<3, 1>(0, 3).setConstant(0.5);
  return to_ndc * perspective * world_to_camera(camera);
}

/// An m44f attribute as pbrt-v4 writes one: element [i][j] of the matrix that multiplies column
/// vectors, row after row.
void add_matrix(OIIO::ImageSpec& spec, const char* name, const Matrix4& m) {
  float values[16];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) values[4 * i + j] = static_cast<float>(m(i, j));
  spec.attribute(name, OIIO::TypeMatrix44, values);
}

void add_vector(OIIO::ImageSpec& spec, const std::string& name, const Eigen::Vector3d& v) {
  const float values[3] = {float(v.x()), float(v.y()), float(v.z())};
  spec.attribute(name, OIIO::TypeVector, values);
}

/// The standard and relrad attributes of an EXR of camera's view.
void add_exr_attributes(OIIO::ImageSpec& spec, const Camera& camera, bool spectral) {
  // R, G, B are linear sRGB: its primaries and D65 white (IEC 61966-2-1), and whiteLuminance,
  // the luminance (cd m^-2) of R = G = B = 1, which relrad's absolute scale makes 1.
  const float chromaticities[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), chromaticities);
  spec.attribute("whiteLuminance", 1.0f);
  add_matrix(spec, "worldToCamera", world_to_camera(camera));
  add_matrix(spec, "worldToNDC", world_to_ndc(camera));
  const CameraSpec& s = camera.spec();
  add_vector(spec, "relrad:position_m", s.position_m);
  add_vector(spec, "relrad:beta", s.beta);
  spec.attribute("relrad:speed", float(camera.aberration().speed()));
  spec.attribute("relrad:gamma", float(camera.aberration().gamma()));
  spec.attribute("relrad:time_s", float(s.time_s));
  if (s.look_at_m) add_vector(spec, "relrad:look_at_m", *s.look_at_m);
  add_vector(spec, "relrad:forward", camera.forward());
  add_vector(spec, "relrad:up", camera.up());
  spec.attribute("relrad:vertical_fov_deg", float(s.vertical_fov_deg));
  spec.attribute("relrad:samples_per_pixel", s.samples_per_pixel);
  spec.attribute("relrad:seed", std::to_string(s.seed));
  spec.attribute("relrad:units:RGB",
                 "linear sRGB (D65), scaled so that luminance is in cd m^-2; not clipped to the "
                 "gamut: out-of-gamut colours have negative components (X, Y, Z hold them exactly)");
  spec.attribute("relrad:units:XYZ", "CIE 1931 XYZ, Y = luminance in cd m^-2");
  spec.attribute("relrad:units:L", "total radiance over all wavelengths, W m^-2 sr^-1");
  spec.attribute("relrad:units:camera",
                 "worldToCamera, worldToNDC: pbrt-v4's convention, world = the observer's frame "
                 "with the scene's axes and origin (m): exact for scene points when beta = 0, "
                 "and at any beta for apparent positions (the apparent mesh's, plus position_m)");
  if (spectral) {
    spec.attribute("spectralLayoutVersion", "1.0");
    spec.attribute("emissiveUnits", "W.m^-2.sr^-1");
    spec.attribute("relrad:units:spectral",
                   "S0.<wavelength>nm: spectral radiance, W m^-2 sr^-1 nm^-1, at the observed "
                   "wavelength (Fichet et al. 2021 layout, as pbrt-v4's spectral film)");
  }
}

}  // namespace

bool is_image_path(const std::filesystem::path& file) {
  std::string ext = lower_extension(file);
  return ext == ".exr" || ext == ".png";
}

void write_exr(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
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
  // No capture date: OpenImageIO 2.4 stamps the current time as capDate unless DateTime is
  // present, and writes DateTime only if it is a string. An int DateTime is present and
  // skipped, so the same render gives the same bytes and no made-up (1970) date. Skipping it
  // is reported on OpenImageIO's debug channel, which Debian's build leaves on: off unless the
  // user asked for it (OPENIMAGEIO_DEBUG).
  if (!std::getenv("OPENIMAGEIO_DEBUG")) OIIO::attribute("debug", 0);
  spec.attribute("DateTime", 0);
  add_exr_attributes(spec, camera, extra > 0);
  for (const auto& [name, value] : metadata)
    if (!name.starts_with("observer:")) spec.attribute("relrad:" + name, value);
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

void write_image(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
                 const ToneSettings& settings, const ImageMetadata& metadata) {
  std::string ext = lower_extension(file);
  if (ext == ".exr")
    write_exr(file, image, camera, metadata);
  else if (ext == ".png")
    write_png(file, image, settings, metadata);
  else
    throw OutputError(file.string() + ": unknown image type \"" + ext + "\" (use .exr or .png)");
}

}  // namespace relrad
