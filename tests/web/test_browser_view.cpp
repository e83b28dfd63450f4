// The exported browser viewer against `relrad view`, in headless Chromium with software WebGL2:
// for the Cornell box and the street, at rest and moving, the viewer's absolute XYZ per pixel
// (its dump) must match relrad view's EXR on >= 99% of the pixels away from silhouettes within
// 2% in luminance and 0.01 in xy, and its screenshot must match relrad view's PNG of the same
// exposure. Prints the viewer's frame time in software GL (a figure, not a test).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "browser.hpp"

namespace relrad::web_test {
namespace {

namespace fs = std::filesystem;


/// One comparison: a scene, a pose (relrad view's options and the viewer's URL parameters),
/// speed along +z and mode.
struct Case {
  const char* name;
  const char* scene;  // examples/<scene>.json
  const char* position;
  const char* fov;
  int width, height;
  double beta;
  const char* mode;
};

std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.name; }

double png_exposure(const fs::path& png) {
  auto in = OIIO::ImageInput::open(png.string());
  return in ? std::stod(in->spec().get_string_attribute("relrad:exposure", "0")) : 0.0;
}

class BrowserView : public ::testing::TestWithParam<Case> {};

TEST_P(BrowserView, MatchesRelradView) {
  const Case& c = GetParam();
  const fs::path vtp = solved_example(c.scene);
  const fs::path web = exported_viewer(vtp);
  const std::string stem = (web_work / c.name).string();
  std::ostringstream beta, size;
  beta << "0,0," << c.beta;
  size << c.width << "x" << c.height;
  // relrad view: 16 jittered samples per pixel, the PNG exposure from the same view at rest.
  const CommandRun view = run(relrad_command("view " + vtp.string() +
                                    " --position " + c.position + " --forward 0,0,1 --up 0,1,0 --fov " +
                                    c.fov + " --beta " + beta.str() + " --mode " + c.mode + " --size " +
                                    size.str() + " --spp 16 -o " + stem + ".exr -o " + stem + ".png"));
  ASSERT_EQ(view.exit_code, 0) << view.out;
  const double exposure = png_exposure(stem + ".png");
  ASSERT_GT(exposure, 0.0);
  std::ostringstream url;
  url << "file://" << fs::absolute(web / "index.html").string() << "?ui=0&dump=xyz&size=" << size.str()
      << "&pos=" << c.position << "&forward=0,0,1&up=0,1,0&fov=" << c.fov << "&beta=" << beta.str()
      << "&mode=" << c.mode << "&exposure=" << exposure;
  const nlohmann::json dump = open_page(url.str(), c.width, c.height, stem + "_browser.png");
  ASSERT_FALSE(dump.is_null());
  ASSERT_EQ(dump["width"], c.width);
  XyzImage browser{c.width, c.height, dump["x"].get<std::vector<float>>(), dump["y"].get<std::vector<float>>(),
                   dump["z"].get<std::vector<float>>()};
  const XyzImage reference = read_exr_xyz(stem + ".exr");
  // Silhouettes: 2 pixels either side of a change of planar region (the 16 samples of relrad
  // view's pixels straddle it there, the viewer samples the pixel centre).
  const std::vector<char> mask =
      away_from_silhouettes(dump["region"].get<std::vector<float>>(), c.width, c.height, 2);
  std::vector<unsigned char> failures;
  const Agreement xyz = compare_xyz(browser, reference, mask, &failures);
  write_failure_map(stem + "_failures.png", failures, mask, c.width, c.height);
  EXPECT_GE(xyz.fraction(), 0.99) << xyz.summary();
  EXPECT_GE(xyz.compared, 0.5 * c.width * c.height) << "the mask leaves too little";

  // Screenshot against the PNG: 2% in luminance moves an sRGB code by at most 2.24 (where the
  // curve is steepest in ln L, at white), so with both sides rounded codes differ by <= 3.
  int w = 0, h = 0, w2 = 0, h2 = 0;
  const auto shot = read_png_rgb(stem + "_browser.png", w, h);
  const auto png = read_png_rgb(stem + ".png", w2, h2);
  ASSERT_EQ(w, w2);
  ASSERT_EQ(h, h2);
  long compared = 0, close = 0;
  for (size_t p = 0; p < mask.size(); ++p) {
    if (!mask[p]) continue;
    ++compared;
    int worst = 0;
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int(shot[3 * p + k]) - int(png[3 * p + k])));
    close += worst <= 3;
  }
  EXPECT_GE(close, 0.99 * compared) << close << " of " << compared << " screenshot pixels within 3 codes";

  // The viewer's own rest exposure against relrad view's: both 0.18 over the log-average
  // luminance of the rest view (relrad view jitters 1 sample per pixel, the viewer takes centres).
  const double rest = dump["exposure_rest"].get<double>();
  EXPECT_NEAR(rest / exposure, 1.0, 0.02);
  std::cout << "relrad web: " << c.name << ": " << xyz.summary() << "; screenshot " << close << " of "
            << compared << " within 3 codes; exposure rest " << rest << " (relrad view " << exposure
            << "); software GL (" << dump["renderer"].get<std::string>() << "): frame "
            << dump["frame_ms"].get<double>() << " ms at " << size.str() << ", cube map "
            << dump["cube_size"] << "^2 x 6 in " << dump["cube_ms"].get<double>() << " ms\n";
}

INSTANTIATE_TEST_SUITE_P(
    CornellAndStreet, BrowserView,
    ::testing::Values(
        Case{"cornell_rest", "cornell_box/cornell_box.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.0, "full"},
        Case{"cornell_blackbody_rest", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.0, "full"},
        Case{"cornell_beta0.5", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.5, "full"},
        Case{"cornell_beta0.9", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.9, "full"},
        // The other modes of relrad view, at 0.9c.
        Case{"cornell_beta0.9_geometry", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.9, "geometry"},
        Case{"cornell_beta0.9_doppler", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.9, "doppler"},
        Case{"cornell_beta0.9_searchlight", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.9, "searchlight"},
        Case{"cornell_beta0.9_chang1996", "cornell_box/cornell_box_blackbody.json", "0.278,0.273,-0.8", "39.3", 256, 256, 0.9, "chang1996"},
        Case{"street_rest", "street/street.json", "0,1.7,-2", "60", 320, 180, 0.0, "full"},
        Case{"street_beta0.5", "street/street.json", "0,1.7,-2", "60", 320, 180, 0.5, "full"},
        Case{"street_beta0.8", "street/street.json", "0,1.7,-2", "60", 320, 180, 0.8, "full"}),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string n = info.param.name;
      for (char& ch : n) if (ch == '.') ch = '_';
      return n;
    });

}  // namespace
}  // namespace relrad::web_test
