// Helpers of the browser tests: headless Chromium (software GL) opening an exported viewer, and
// the comparison of its pictures with `relrad view`'s.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace relrad::web_test {

/// Output and exit status of a shell command (stderr merged into out).
struct CommandRun {
  int exit_code = -1;
  std::string out;
};
CommandRun run(const std::string& command);

/// Folder of the tests' files (in the build tree).
inline const std::filesystem::path web_work = "web_work";
/// `relrad ARGUMENTS --quiet` (the binary under test), stderr merged.
std::string relrad_command(const std::string& arguments);
/// examples/<scene> (e.g. "cornell_box/cornell_box.json") solved into web_work and exported as
/// a viewer (exported_viewer), unless both are there already (ctest's fixture
/// web_solve_examples makes them afresh); returns the solution file.
std::filesystem::path solved_example(const std::string& scene);
std::filesystem::path exported_viewer(const std::filesystem::path& solution);

/// The Chromium binary: $RELRAD_CHROMIUM, else `chromium` on PATH. Empty if neither runs; the
/// tests then fail (never skip) with how to install it.
std::string chromium();

/// Open url in headless Chromium at a window of width x height with SwiftShader's software
/// WebGL2, wait for the page to finish (it must write <pre id="relrad-dump">JSON</pre>), save a
/// screenshot to `screenshot` (if not empty) and return that JSON. Fails the test (ADD_FAILURE)
/// and returns null on any error, printing Chromium's output.
nlohmann::json open_page(const std::string& url, int width, int height,
                         const std::filesystem::path& screenshot = {});

/// The same without a dump: the page's DOM after it has run (empty, with ADD_FAILURE, if
/// Chromium failed).
std::string open_page_dom(const std::string& url, int width, int height,
                          const std::filesystem::path& screenshot = {});

/// Per-pixel CIE XYZ, row-major from the top-left, Y in cd m^-2.
struct XyzImage {
  int width = 0, height = 0;
  std::vector<float> x, y, z;
};
/// The X, Y, Z channels of an EXR written by `relrad view`.
XyzImage read_exr_xyz(const std::filesystem::path& file);
/// 8-bit RGB codes of a PNG (3 per pixel).
std::vector<unsigned char> read_png_rgb(const std::filesystem::path& file, int& width, int& height);

/// Pixels away from silhouettes: every pixel within `radius` (a square) shows the same planar
/// region (region ids per pixel from the viewer's dump; -1 sky, -2 a back face).
std::vector<char> away_from_silhouettes(const std::vector<float>& region, int width, int height,
                                        int radius);

/// Agreement of two XYZ images on the masked pixels: the fraction with |Y_a - Y_b| <= 2% of
/// Y_b and, where both have colour (X + Y + Z > 0), |x_a - x_b| and |y_a - y_b| <= 0.01.
struct Agreement {
  long compared = 0, luminance_ok = 0, chromaticity_ok = 0, both_ok = 0;
  long luminance_by_neighbours = 0;  // of luminance_ok: only within the neighbours' range
  double fraction() const { return compared ? double(both_ok) / compared : 0.0; }
  std::string summary() const;
};
/// a: the viewer's image (pixel centres), b: relrad view's (its pixels' sample means). A pixel's
/// luminance agrees within 2% of b's, or within the range of b's 3x3 neighbourhood widened by
/// 2% (sub-pixel variation, see browser.cpp); xy within 0.01.
/// failures (optional): per pixel 0 agree or masked, 1 luminance off, 2 xy off, 3 both.
Agreement compare_xyz(const XyzImage& a, const XyzImage& b, const std::vector<char>& mask,
                      std::vector<unsigned char>* failures = nullptr);
/// Save a map of compare_xyz's failures beside the test's images (grey: masked, red:
/// luminance, blue: xy, magenta: both) for a look at where they are.
void write_failure_map(const std::filesystem::path& png, const std::vector<unsigned char>& failures,
                       const std::vector<char>& mask, int width, int height);

}  // namespace relrad::web_test
