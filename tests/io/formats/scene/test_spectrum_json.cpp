// Spectrum forms of the scene format, read through io/spectrum_json.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/formats/scene/spectrum_json.hpp"
#include "radiosity/cie.hpp"

namespace relrad {
namespace {

struct Reader {
  Diagnostics diagnostics;
  JsonChecker checker{"s.json", diagnostics};
  SpectrumReader spectra{checker, std::filesystem::path(RELRAD_SOURCE_DIR) / "examples/cornell_box"};
  nlohmann::json value;

  std::optional<Spectrum> read(const std::string& text, SpectrumRole role) {
    value = nlohmann::json::parse(text);
    return spectra.read({&value, "/x"}, role);
  }
};

TEST(SpectrumJson, LuminanceScalesEmissionToTheTarget) {
  Reader r;
  const auto s = r.read(R"({"type": "blackbody", "temperature_k": 5000, "luminance_cd_m2": 250})",
                        SpectrumRole::Emission);
  ASSERT_TRUE(s.has_value());
  // The scale is computed with the same luminance integral, so only rounding separates them.
  EXPECT_NEAR(spectrum_luminance(*s), 250.0, 1e-9 * 250.0);
  EXPECT_EQ(s->temperature_k(), 5000.0);
}

TEST(SpectrumJson, ScaleMultipliesEveryValue) {
  Reader r;
  const auto unit = r.read(R"({"type": "blackbody", "temperature_k": 3000})", SpectrumRole::Emission);
  const auto scaled =
      r.read(R"({"type": "blackbody", "temperature_k": 3000, "scale": 2.5})", SpectrumRole::Emission);
  for (double nm : {300.0, 555.0, 2000.0}) EXPECT_DOUBLE_EQ((*scaled)(nm), 2.5 * (*unit)(nm));
}

TEST(SpectrumJson, CsvColumnsAndSingleColumnFiles) {
  Reader r;
  const auto red = r.read(
      R"({"type": "tabulated", "file": "cornell_box_reflectance.csv", "column": "red", "extend": "zero"})",
      SpectrumRole::Reflectance);
  ASSERT_TRUE(red.has_value());
  EXPECT_DOUBLE_EQ((*red)(400.0), 0.04);  // first data row of the file
  EXPECT_EQ((*red)(399.0), 0.0);          // extend zero
  const auto light = r.read(R"({"type": "tabulated", "file": "cornell_box_light.csv", "extend": "clamp"})",
                            SpectrumRole::Emission);
  ASSERT_TRUE(light.has_value());
  EXPECT_DOUBLE_EQ((*light)(550.0), 0.5 * (8 + 15.6));  // midway between the 500 and 600 nm rows
  EXPECT_FALSE(r.diagnostics.has_errors());
}

TEST(SpectrumJson, NamedSpectraAreReusedAndCheckedPerRole) {
  Reader r;
  const nlohmann::json library = nlohmann::json::parse(
      R"({"grey": 0.5, "hot": {"type": "blackbody", "temperature_k": 6000, "luminance_cd_m2": 1}})");
  r.spectra.read_library({&library, "/spectra"});
  EXPECT_EQ(r.read(R"("grey")", SpectrumRole::Reflectance)->uniform_value(), 0.5);
  EXPECT_FALSE(r.read(R"("hot")", SpectrumRole::Reflectance).has_value());
  ASSERT_EQ(r.diagnostics.error_count(), 1);
  EXPECT_EQ(r.diagnostics.all()[0].message,
            "spectrum \"hot\" has luminance_cd_m2, which applies to emission only, but is used as "
            "a reflectance");
}

TEST(SpectrumJson, CoverageOfTheGrid) {
  Reader r;
  r.read(R"({"type": "tabulated", "wavelengths_nm": [300, 900], "values": [0.1, 0.2], "extend": "error"})",
         SpectrumRole::Reflectance);
  r.spectra.check_coverage(WavelengthGrid::for_max_beta(0.0));  // 360-830 nm: covered
  EXPECT_TRUE(r.diagnostics.all().empty());
  r.spectra.check_coverage(WavelengthGrid::for_max_beta(0.5));  // 207.8-1437.6 nm: not covered
  ASSERT_EQ(r.diagnostics.error_count(), 1);
  EXPECT_EQ(r.diagnostics.all()[0].place, "/x");
}

}  // namespace
}  // namespace relrad
