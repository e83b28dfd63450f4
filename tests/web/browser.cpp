#include "browser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include <unistd.h>

#include <OpenImageIO/imageio.h>

namespace relrad::web_test {

CommandRun run(const std::string& command) {
  CommandRun r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[65536];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string relrad_command(const std::string& arguments) {
  return std::string(RELRAD_BINARY) + " " + arguments + " --quiet";
}

std::filesystem::path exported_viewer(const std::filesystem::path& solution) {
  return web_work / (solution.stem().string() + "_web");
}

std::filesystem::path solved_example(const std::string& scene) {
  namespace fs = std::filesystem;
  static std::map<std::string, fs::path> done;
  if (done.count(scene)) return done[scene];
  fs::create_directories(web_work);
  const fs::path json = fs::path(RELRAD_SOURCE_DIR) / "examples" / scene;
  const fs::path vtp = web_work / (json.stem().string() + ".vtp");
  // Under ctest the fixture web_solve_examples (solve_examples.sh) has made them; when the
  // test binary runs alone, make them here.
  if (fs::exists(vtp) && fs::exists(exported_viewer(vtp) / "scene.js")) return done[scene] = vtp;
  const CommandRun solve = run(relrad_command("solve " + json.string() + " -o " + vtp.string()));
  EXPECT_EQ(solve.exit_code, 0) << solve.out;
  const CommandRun e = run(relrad_command("export " + vtp.string() + " -o " + exported_viewer(vtp).string() + "/"));
  EXPECT_EQ(e.exit_code, 0) << e.out;
  return done[scene] = vtp;
}

std::string chromium() {
  const char* env = std::getenv("RELRAD_CHROMIUM");
  const std::string binary = env && *env ? env : "chromium";
  return run(binary + " --version").exit_code == 0 ? binary : std::string();
}

std::string open_page_dom(const std::string& url, int width, int height,
                          const std::filesystem::path& screenshot) {
  const std::string binary = chromium();
  if (binary.empty()) {
    ADD_FAILURE() << "headless Chromium is needed for the browser tests: apt-get install chromium "
                     "(or set RELRAD_CHROMIUM); run ctest -LE browser to leave them out";
    return {};
  }
  // Software WebGL2 through ANGLE's SwiftShader backend; no sandbox (CI runs as root); a
  // generous virtual-time budget lets the page finish before the DOM is dumped.
  // A profile of its own per run: Chromium instances sharing one refuse to start side by side.
  std::string profile_template = (std::filesystem::temp_directory_path() / "relrad-chromium-XXXXXX").string();
  const char* profile = mkdtemp(profile_template.data());
  if (!profile) {
    ADD_FAILURE() << "cannot create a Chromium profile folder in " << std::filesystem::temp_directory_path();
    return {};
  }
  std::ostringstream cmd;
  cmd << binary << " --headless --user-data-dir=" << profile << " --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
      << " --no-first-run --disable-extensions --disable-background-networking"
      << " --disable-component-update --disable-sync --force-device-scale-factor=1 --hide-scrollbars"
      << " --window-size=" << width << "," << height << " --virtual-time-budget=60000"
      << (screenshot.empty() ? "" : " --screenshot=" + screenshot.string()) << " --dump-dom '" << url
      << "' 2>/dev/null";
  const CommandRun r = run(cmd.str());
  std::error_code ec;
  std::filesystem::remove_all(profile, ec);
  if (r.exit_code != 0) {
    ADD_FAILURE() << "Chromium failed on " << url << " (exit " << r.exit_code << "):\n" << r.out.substr(0, 4000);
    return {};
  }
  return r.out;
}

nlohmann::json open_page(const std::string& url, int width, int height,
                         const std::filesystem::path& screenshot) {
  const std::string dom = open_page_dom(url, width, height, screenshot);
  if (dom.empty()) return nullptr;
  const CommandRun r{0, dom};
  const std::string open = "<pre id=\"relrad-dump\">";
  const size_t begin = r.out.find(open);
  const size_t end = r.out.find("</pre>", begin == std::string::npos ? 0 : begin);
  if (r.exit_code != 0 || begin == std::string::npos || end == std::string::npos) {
    ADD_FAILURE() << "Chromium did not produce the viewer's dump for " << url << " (exit "
                  << r.exit_code << "):\n" << r.out.substr(0, 4000);
    return nullptr;
  }
  return nlohmann::json::parse(r.out.substr(begin + open.size(), end - begin - open.size()));
}

XyzImage read_exr_xyz(const std::filesystem::path& file) {
  XyzImage image;
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) {
    ADD_FAILURE() << "cannot open " << file;
    return image;
  }
  const OIIO::ImageSpec& spec = in->spec();
  image.width = spec.width;
  image.height = spec.height;
  std::vector<float> all(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data());
  auto channel = [&](const char* name) {
    for (int c = 0; c < spec.nchannels; ++c)
      if (spec.channelnames[c] == name) return c;
    ADD_FAILURE() << file << " has no channel " << name;
    return 0;
  };
  const int cx = channel("X"), cy = channel("Y"), cz = channel("Z");
  for (size_t p = 0; p < all.size() / spec.nchannels; ++p) {
    image.x.push_back(all[p * spec.nchannels + cx]);
    image.y.push_back(all[p * spec.nchannels + cy]);
    image.z.push_back(all[p * spec.nchannels + cz]);
  }
  return image;
}

std::vector<unsigned char> read_png_rgb(const std::filesystem::path& file, int& width, int& height) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) {
    ADD_FAILURE() << "cannot open " << file;
    return {};
  }
  const OIIO::ImageSpec& spec = in->spec();
  width = spec.width;
  height = spec.height;
  std::vector<unsigned char> all(static_cast<size_t>(width) * height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, all.data());
  std::vector<unsigned char> rgb;
  for (size_t p = 0; p < all.size() / spec.nchannels; ++p)
    for (int c = 0; c < 3; ++c) rgb.push_back(all[p * spec.nchannels + c]);
  return rgb;
}

std::vector<char> away_from_silhouettes(const std::vector<float>& region, int w, int h, int radius) {
  std::vector<char> mask(static_cast<size_t>(w) * h, 0);
  for (int y = radius; y < h - radius; ++y)
    for (int x = radius; x < w - radius; ++x) {
      const float r = region[static_cast<size_t>(y) * w + x];
      bool same = true;
      for (int dy = -radius; dy <= radius && same; ++dy)
        for (int dx = -radius; dx <= radius && same; ++dx)
          same = region[static_cast<size_t>(y + dy) * w + x + dx] == r;
      mask[static_cast<size_t>(y) * w + x] = same;
    }
  return mask;
}

Agreement compare_xyz(const XyzImage& a, const XyzImage& b, const std::vector<char>& mask,
                      std::vector<unsigned char>* failures) {
  Agreement g;
  if (failures) failures->assign(mask.size(), 0);
  for (size_t p = 0; p < mask.size(); ++p) {
    if (!mask[p]) continue;
    ++g.compared;
    bool lum = std::fabs(a.y[p] - b.y[p]) <= 0.02 * std::fabs(b.y[p]);
    if (!lum && b.width > 2) {
      // The viewer samples the pixel's centre, relrad view averages 16 jittered samples over
      // it: where the shading varies within a pixel (elements a few pixels wide, their kinks
      // and contact lines) the two differ by up to that variation. The centre's value lies
      // between the 16-sample means of the pixel's neighbours, so within their range (+-2%)
      // it agrees; away from the image border only.
      const long x = static_cast<long>(p % b.width), y = static_cast<long>(p / b.width);
      if (x > 0 && y > 0 && x + 1 < b.width && y + 1 < b.height) {
        float lo = b.y[p], hi = b.y[p];
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const float v = b.y[static_cast<size_t>((y + dy) * b.width + x + dx)];
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
        lum = a.y[p] >= 0.98f * lo && a.y[p] <= 1.02f * hi;
        g.luminance_by_neighbours += lum;
      }
    }
    const double sa = a.x[p] + a.y[p] + a.z[p], sb = b.x[p] + b.y[p] + b.z[p];
    bool chroma = true;
    if (sa > 0.0 && sb > 0.0)
      chroma = std::fabs(a.x[p] / sa - b.x[p] / sb) <= 0.01 && std::fabs(a.y[p] / sa - b.y[p] / sb) <= 0.01;
    g.luminance_ok += lum;
    g.chromaticity_ok += chroma;
    g.both_ok += lum && chroma;
    if (failures) (*failures)[p] = static_cast<unsigned char>((lum ? 0 : 1) + (chroma ? 0 : 2));
  }
  return g;
}

void write_failure_map(const std::filesystem::path& png, const std::vector<unsigned char>& failures,
                       const std::vector<char>& mask, int width, int height) {
  std::vector<unsigned char> rgb;
  for (size_t p = 0; p < mask.size(); ++p) {
    const unsigned char f = failures[p];
    const bool lum = f & 1, chroma = f & 2;
    rgb.push_back(!mask[p] ? 96 : lum ? 255 : 0);
    rgb.push_back(!mask[p] ? 96 : 0);
    rgb.push_back(!mask[p] ? 96 : chroma ? 255 : 0);
  }
  auto out = OIIO::ImageOutput::create(png.string());
  if (!out || !out->open(png.string(), OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8))) return;
  out->write_image(OIIO::TypeDesc::UINT8, rgb.data());
  out->close();
}

std::string Agreement::summary() const {
  std::ostringstream s;
  s << both_ok << " of " << compared << " pixels away from silhouettes agree ("
    << 100.0 * fraction() << "%; luminance within 2%: " << luminance_ok
    << " (of which within the range of relrad's 3x3 neighbours: " << luminance_by_neighbours
    << "), xy within 0.01: " << chromaticity_ok << ")";
  return s.str();
}

}  // namespace relrad::web_test
