// image_file.hpp's functions in relrad_io: they load librelrad_image.so (image_module.hpp) on
// first use and call its writers; is_image_path needs no module.
#include <dlfcn.h>

#include <atomic>
#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "io/formats/image/image_module.hpp"
#include "io/guards/atomic_file.hpp"

namespace relrad {

namespace {

/// The module beside the running executable (build/relrad and build/librelrad_image.so), else
/// where the build put it (RELRAD_IMAGE_MODULE; test programs run from build/tests/).
std::atomic<bool> g_loaded{false};

const ImageModule& image_module() {
  static const ImageModule* module = [] {
    std::vector<std::filesystem::path> candidates;
    std::error_code error;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
    if (!error) candidates.push_back(self.parent_path() / "librelrad_image.so");
    candidates.emplace_back(RELRAD_IMAGE_MODULE);
    std::string reasons;
    for (const auto& file : candidates) {
      void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        reasons += std::string("; ") + dlerror();
        continue;
      }
      using Entry = const ImageModule* (*)();
      if (const auto entry = reinterpret_cast<Entry>(dlsym(handle, image_module_entry))) {
        g_loaded = true;
        return entry();
      }
      reasons += "; " + file.string() + ": no " + image_module_entry;
    }
    throw OutputError("cannot load relrad's image writer (librelrad_image.so)" + reasons);
  }();
  return *module;
}

}  // namespace

bool image_writer_loaded() { return g_loaded; }

bool is_image_path(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr" || ext == ".png";
}

void write_exr(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
               const ImageMetadata& metadata) {
  image_module().exr(file, image, camera, metadata);
}

void write_png(const std::filesystem::path& file, const RenderedImage& image,
               const ToneSettings& settings, const ImageMetadata& metadata) {
  image_module().png(file, image, settings, metadata);
}

void write_image(const std::filesystem::path& file, const RenderedImage& image, const Camera& camera,
                 const ToneSettings& settings, const ImageMetadata& metadata) {
  image_module().image(file, image, camera, settings, metadata);
}

}  // namespace relrad
