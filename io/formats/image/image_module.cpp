// The entry point of librelrad_image.so (built from this file and image_file.cpp only).
#include "io/formats/image/image_module.hpp"

extern "C" const relrad::ImageModule* relrad_image_module() {
  static const relrad::ImageModule module{&relrad::write_exr, &relrad::write_png,
                                          &relrad::write_image};
  return &module;
}
