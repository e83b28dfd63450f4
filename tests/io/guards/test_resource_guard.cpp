// Memory estimates and the refusal message (io/guards/resource_guard.hpp), and the meshing guard that
// refuses a patch_size that would make billions of patches before any triangle is made.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "io/guards/resource_guard.hpp"
#include "io/formats/scene/scene_reader.hpp"

namespace relrad {
namespace {

/// This process's resident memory, MB (2^20 bytes): the cap counts it (larger under ASan).
double resident_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0.0;
}

/// Sets RELRAD_MEMORY_LIMIT_MB for the scope to `mb` above what the process holds now.
struct MemoryLimit {
  explicit MemoryLimit(double mb) {
    setenv("RELRAD_MEMORY_LIMIT_MB", std::to_string(resident_mb() + mb).c_str(), 1);
  }
  ~MemoryLimit() { unsetenv("RELRAD_MEMORY_LIMIT_MB"); }
};

TEST(ResourceGuard, AvailableMemoryHonoursTheEnvironmentCap) {
  const MemoryLimit limit(100);
  const auto available = available_memory_bytes();
  ASSERT_TRUE(available);
  EXPECT_LE(*available, 100.0 * 1024 * 1024);
  EXPECT_GT(*available, 0.0);
}

TEST(ResourceGuard, SolveEstimateScalesWithPatchesAndBins) {
  auto total = [](double patches, double bins) {
    double sum = 0;
    for (const MemoryItem& m : solve_memory(patches, patches / 2, bins, expected_links(patches, 0.005)))
      sum += m.bytes;
    return sum;
  };
  // At least the 4-byte radiosity per patch and bin the solution file alone holds.
  EXPECT_GE(total(10000, 64), 10000.0 * 64 * 4);
  // Linear in the patches (their links and rows) above a fixed part (the ray batches and the
  // heap's kept scratch): the second 10k patches cost what the first did, at least their links.
  EXPECT_NEAR(total(20000, 64) - total(10000, 64), total(10000, 64) - total(0, 64), 1.0);
  EXPECT_GE(total(20000, 64) - total(10000, 64), 10000.0 * 250 * bytes_per_link);
  EXPECT_GT(total(10000, 128), total(10000, 64));
  EXPECT_DOUBLE_EQ(expected_links(1000, 0.005), 250000.0) << "250 per patch at the default";
  EXPECT_DOUBLE_EQ(expected_links(1000, 0.02), 125000.0) << "half as many at 4x the threshold";
}

TEST(ResourceGuard, RefusalNamesTheTaskTheSizesAndTheSettings) {
  const MemoryLimit limit(60);  // MB above the process's resident memory
  try {
    check_memory("solving x.json", solve_memory(10000, 5000, 64, expected_links(10000, 0.005)));  // 213 MB
    FAIL() << "not refused";
  } catch (const ResourceError& e) {
    const std::string m = e.what();
    for (const char* part : {"solving x.json", "would need about", "MB of memory", "MB is available",
                             "meshing.patch_count", "wavelengths.bins", "form-factor links"})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
  EXPECT_NO_THROW(check_memory("small", solve_memory(10, 5, 4, expected_links(10, 0.005))));
  EXPECT_THROW(check_memory("image", image_memory(32768, 32768, 0)), ResourceError);
}

TEST(ResourceGuard, FormatBytes) {
  EXPECT_EQ(format_bytes(512), "512 bytes");
  EXPECT_EQ(format_bytes(1.5e9), "1.5 GB");
  EXPECT_EQ(format_bytes(320e6), "320 MB");
}

// A 1 m sphere at 0.1 mm edges would be 1.5e9 patches: refused at the setting, not meshed.
TEST(ResourceGuard, TinyPatchSizeIsRefusedBeforeMeshing) {
  for (const char* text :
       {R"({"format_version": 1, "meshing": {"patch_size": 1e-4},
            "materials": {"m": {"reflectance": 0.5, "emission": 1}},
            "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})",
        R"({"format_version": 1,
            "materials": {"m": {"reflectance": 0.5, "emission": 1}},
            "shapes": [{"type": "rectangle", "corner": [0, 0, 0], "u": [1000, 0, 0],
                        "v": [0, 1000, 0], "patch_size": 0.01, "material": "m"}]})"}) {
    Diagnostics diagnostics;
    EXPECT_THROW(load_scene_text(text, "tiny.json", ".", diagnostics), InputError);
    ASSERT_EQ(diagnostics.error_count(), 1) << text;
    const Diagnostic& d = diagnostics.all()[0];
    EXPECT_TRUE(d.place == "/meshing/patch_size" || d.place == "/shapes/0/patch_size") << d.place;
    EXPECT_NE(d.message.find("patches"), std::string::npos) << d.message;
    EXPECT_NE(d.message.find("raise it"), std::string::npos) << d.message;
  }
}

// The fuzz target's bounds: the default patch count is lowered, and counts or patch sizes over
// the maximum are errors at the setting (before meshing).
TEST(ResourceGuard, SceneLimitsBoundThePatchCount) {
  SceneLimits limits;
  limits.max_patch_count = 1000;
  limits.default_patch_count = 300;
  const std::string shapes = R"("materials": {"m": {"reflectance": 0.5, "emission": 1}},
      "shapes": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})";
  Diagnostics ok;
  const Scene scene = load_scene_text(R"({"format_version": 1, )" + shapes, "s.json", ".", ok, limits);
  // patch_count is met within 5% (mesh/build_patch_mesh.cpp).
  EXPECT_NEAR(scene.mesh.face_count(), 300, 0.05 * 300);
  for (const char* meshing : {R"("meshing": {"patch_count": 5000}, )", R"("meshing": {"patch_size": 0.05}, )"}) {
    Diagnostics d;
    EXPECT_THROW(load_scene_text(std::string(R"({"format_version": 1, )") + meshing + shapes, "s.json",
                                 ".", d, limits),
                 InputError);
    ASSERT_EQ(d.error_count(), 1) << meshing;
    EXPECT_TRUE(d.all()[0].place == "/meshing/patch_count" || d.all()[0].place == "/meshing/patch_size")
        << d.all()[0].place;
  }
}

}  // namespace
}  // namespace relrad
