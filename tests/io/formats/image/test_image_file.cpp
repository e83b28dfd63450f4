// The EXR header as other tools read it: OpenImageIO's reader (the attribute types) and
// exrheader (OpenEXR's own names and types), for a small image written by write_exr.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "io/formats/image/image_file.hpp"
#include "radiosity/cie.hpp"

namespace relrad {
namespace {

namespace fs = std::filesystem;

std::string run(const std::string& command) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  char buffer[4096];
  while (pipe && fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  return out;
}

/// A 5x3 image whose pixel (1, 0) is out of the sRGB gamut (a saturated spectral green).
RenderedImage small_image() {
  RenderedImage image;
  image.width = 5;
  image.height = 3;
  image.spectral_nm = {450.0, 550.5, 1234.5678};
  const size_t n = 15;
  image.xyz.assign(3 * n, 1.0f);
  image.total.assign(n, 2.0f);
  image.spectral.assign(3 * n, 0.5f);
  const float green[3] = {0.2f, 1.0f, 0.1f};  // x = 0.15, y = 0.77: outside the sRGB triangle
  std::copy(green, green + 3, image.xyz.begin() + 3);
  return image;
}

CameraSpec moving_camera() {
  CameraSpec spec;
  spec.position_m = Eigen::Vector3d(0.5, -0.25, 2.0);
  spec.beta = Eigen::Vector3d(0.3, 0.0, -0.4);
  spec.forward = Eigen::Vector3d(0.2, 0.1, -1.0);
  spec.up = Eigen::Vector3d(0.0, 1.0, 0.0);
  spec.vertical_fov_deg = 50.0;
  spec.width = 5;
  spec.height = 3;
  spec.samples_per_pixel = 4;
  return spec;
}

class ExrHeader : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("relrad_exr_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    write_exr(dir / "a.exr", small_image(), Camera(moving_camera()),
              {{"mode", "full"}, {"solution", "box.vtp"}, {"observer:beta", "replaced"}});
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
  static OIIO::ImageSpec spec() {
    auto in = OIIO::ImageInput::open((dir / "a.exr").string());
    EXPECT_TRUE(in) << OIIO::geterror();
    return in ? in->spec() : OIIO::ImageSpec();
  }
  static inline fs::path dir;
};

TEST_F(ExrHeader, SpectralChannelsFollowPbrtV4sSpectralFilm) {
  const OIIO::ImageSpec s = spec();
  // pbrt-v4 SpectralFilm: "S0." + StringPrintf("%.3fnm", lambda) with '.' -> ','.
  const std::vector<std::string> expected = {"R", "G", "B", "X", "Y", "Z", "L",
                                             "S0.450,000nm", "S0.550,500nm", "S0.1234,568nm"};
  std::vector<std::string> names(s.channelnames.begin(), s.channelnames.end());
  std::sort(names.begin(), names.end());
  std::vector<std::string> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(names, sorted);  // OpenEXR stores channels sorted by name
  EXPECT_EQ(s.get_string_attribute("spectralLayoutVersion"), "1.0");
  EXPECT_EQ(s.get_string_attribute("emissiveUnits"), "W.m^-2.sr^-1");
}

TEST_F(ExrHeader, StandardAttributesAreTyped) {
  const OIIO::ImageSpec s = spec();
  const OIIO::ParamValue* chroma = s.find_attribute("chromaticities");
  ASSERT_TRUE(chroma);
  ASSERT_EQ(chroma->type(), OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8));
  const float* c = static_cast<const float*>(chroma->data());
  // IEC 61966-2-1: R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06), D65 (0.3127, 0.3290).
  const std::array<float, 8> srgb = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(c[i], srgb[i]) << i;
  EXPECT_EQ(s.get_float_attribute("whiteLuminance", -1.0f), 1.0f);
  EXPECT_FALSE(s.find_attribute("DateTime"));  // no capDate: the same render, the same bytes
  EXPECT_FALSE(s.find_attribute("capDate"));
  const Camera camera(moving_camera());
  const OIIO::ParamValue* beta = s.find_attribute("relrad:beta");
  ASSERT_TRUE(beta);
  EXPECT_EQ(beta->type().aggregate, OIIO::TypeDesc::VEC3);
  EXPECT_EQ(beta->type().basetype, OIIO::TypeDesc::FLOAT);
  EXPECT_EQ(static_cast<const float*>(beta->data())[2], -0.4f);
  ASSERT_TRUE(s.find_attribute("relrad:position_m"));
  EXPECT_EQ(s.find_attribute("relrad:position_m")->type().aggregate, OIIO::TypeDesc::VEC3);
  EXPECT_EQ(s.get_float_attribute("relrad:speed"), 0.5f);
  EXPECT_FLOAT_EQ(s.get_float_attribute("relrad:gamma"), float(1.0 / std::sqrt(0.75)));
  EXPECT_EQ(s.get_float_attribute("relrad:vertical_fov_deg"), 50.0f);
  const OIIO::ParamValue* spp = s.find_attribute("relrad:samples_per_pixel");
  ASSERT_TRUE(spp);
  EXPECT_EQ(spp->type(), OIIO::TypeInt);
  EXPECT_EQ(s.get_int_attribute("relrad:samples_per_pixel"), 4);
  EXPECT_EQ(s.get_string_attribute("relrad:solution"), "box.vtp");
  EXPECT_EQ(s.get_string_attribute("relrad:mode"), "full");
  EXPECT_FALSE(s.find_attribute("relrad:observer:beta"));  // the typed attribute replaces it
  EXPECT_NE(s.get_string_attribute("relrad:units:RGB").find("negative"), std::string::npos);
}

TEST_F(ExrHeader, OutOfGamutColoursKeepNegativeComponents) {
  auto in = OIIO::ImageInput::open((dir / "a.exr").string());
  ASSERT_TRUE(in);
  std::vector<float> rgb(5 * 3 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, rgb.data()));
  const Eigen::Vector3d expected = xyz_to_linear_srgb(Eigen::Vector3d(0.2f, 1.0f, 0.1f));
  ASSERT_LT(expected.minCoeff(), 0.0);  // the test colour is out of gamut
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(rgb[3 + c], float(expected[c])) << c;
}

/// The matrices map a point in the observer's frame (scene axes and origin) to where the
/// camera shows it: worldToCamera to pbrt's camera space (x right, y up, z forward), worldToNDC
/// to pbrt's NDC, here (x, y) = (0.5 + 0.5 x_s, 0.5 + 0.5 y_s), x_s, y_s the screen position
/// with the shorter side (the height, 3 px) spanning [-1, 1].
TEST_F(ExrHeader, CameraMatricesPlacePointsOnTheirPixels) {
  const OIIO::ImageSpec s = spec();
  const OIIO::ParamValue* w2c = s.find_attribute("worldToCamera");
  const OIIO::ParamValue* w2n = s.find_attribute("worldToNDC");
  ASSERT_TRUE(w2c && w2n);
  ASSERT_EQ(w2c->type(), OIIO::TypeMatrix44);
  ASSERT_EQ(w2n->type(), OIIO::TypeMatrix44);
  auto apply = [](const OIIO::ParamValue* m, const Eigen::Vector3d& p) {
    const float* a = static_cast<const float*>(m->data());
    Eigen::Vector4d out;
    for (int i = 0; i < 4; ++i)
      out[i] = a[4 * i] * p.x() + a[4 * i + 1] * p.y() + a[4 * i + 2] * p.z() + a[4 * i + 3];
    return Eigen::Vector3d(out.head<3>() / out[3]);
  };
  const Camera camera(moving_camera());
  for (const auto& [fx, fy] : {std::pair{0.0, 0.0}, std::pair{5.0, 3.0}, std::pair{1.25, 2.5}}) {
    const Eigen::Vector3d d = camera.direction(fx, fy);
    const Eigen::Vector3d p = moving_camera().position_m + 3.5 * d;
    const Eigen::Vector3d c = apply(w2c, p);
    // float matrices: 1e-6 relative of the 3.5 m distance
    EXPECT_NEAR(c.x(), 3.5 * d.dot(camera.right()), 1e-5);
    EXPECT_NEAR(c.y(), 3.5 * d.dot(camera.up()), 1e-5);
    EXPECT_NEAR(c.z(), 3.5 * d.dot(camera.forward()), 1e-5);
    const Eigen::Vector3d ndc = apply(w2n, p);
    const double half_short = 0.5 * 3.0;  // pixels per screen unit
    EXPECT_NEAR(2.5 + (ndc.x() - 0.5) * 2.0 * half_short, fx, 1e-5);
    EXPECT_NEAR(1.5 - (ndc.y() - 0.5) * 2.0 * half_short, fy, 1e-5);
  }
}

TEST_F(ExrHeader, ExrheaderReadsTheStandardAttributes) {
  const std::string out = run("exrheader " + (dir / "a.exr").string());
  for (const char* line : {"chromaticities (type chromaticities)", "whiteLuminance (type float): 1",
                           "worldToCamera (type m44f)", "worldToNDC (type m44f)",
                           "relrad:beta (type v3f): (0.3 0 -0.4)", "relrad:speed (type float): 0.5",
                           "relrad:samples_per_pixel (type int): 4",
                           "spectralLayoutVersion (type string): \"1.0\"",
                           "S0.550,500nm, 32-bit floating-point"})
    EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
  EXPECT_EQ(out.find("capDate"), std::string::npos) << out;
}

}  // namespace
}  // namespace relrad
