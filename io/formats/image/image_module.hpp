// The image writers (image_file.hpp) live in a module, librelrad_image.so, that relrad loads
// the first time it writes an image (image_loader.cpp): OpenImageIO brings about 260 shared
// libraries whose loading and relocation took 0.3 s of every start, `--help` and `check`
// included. The module's undefined symbols (atomic files, tone mapping) resolve against the
// relrad executable, which exports them.
#pragma once

#include "io/formats/image/image_file.hpp"

namespace relrad {

/// The module's functions, as image_file.hpp declares them.
struct ImageModule {
  decltype(&write_exr) exr;
  decltype(&write_png) png;
  decltype(&write_image) image;
};

/// Name of the module's entry point: extern "C" const ImageModule* relrad_image_module().
inline constexpr const char* image_module_entry = "relrad_image_module";

}  // namespace relrad
