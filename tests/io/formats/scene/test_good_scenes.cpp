// The good test scenes and the Cornell box load into the geometry and spectra they describe.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/cie.hpp"

namespace relrad {
namespace {

const std::filesystem::path source = RELRAD_SOURCE_DIR;

Scene load(const std::filesystem::path& file) {
  Diagnostics diagnostics;
  Scene scene = load_scene(file, diagnostics);
  EXPECT_FALSE(diagnostics.has_errors());
  return scene;
}

int material_index(const Scene& scene, const std::string& name) {
  for (std::size_t i = 0; i < scene.materials.size(); ++i)
    if (scene.materials[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no material " << name;
  return -1;
}

double material_area(const Scene& scene, int material) {
  double area = 0.0;
  for (int f = 0; f < scene.mesh.face_count(); ++f)
    if (scene.mesh.material(f) == material) area += scene.mesh.area(f);
  return area;
}

// Every face of the material has this unit normal (1e-9: planar input, remeshing keeps planes).
void expect_normals(const Scene& scene, int material, const Eigen::Vector3d& normal) {
  for (int f = 0; f < scene.mesh.face_count(); ++f) {
    if (scene.mesh.material(f) != material) continue;
    ASSERT_LT((scene.mesh.normal(f) - normal).norm(), 1e-9) << "face " << f;
  }
}

TEST(GoodScene, FurnaceSphereFacesInward) {
  const Scene scene = load(source / "tests/scenes/furnace_sphere.json");
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.materials[0].reflectance.uniform_value(), 0.5);
  ASSERT_TRUE(scene.materials[0].emission.has_value());
  EXPECT_EQ((*scene.materials[0].emission)(550.0), 1.0);
  EXPECT_GE(scene.max_beta, 0.5 - 1e-9);  // the grid was built for 0.5
  EXPECT_EQ(scene.grid.bins(), 16);
  for (int f = 0; f < scene.mesh.face_count(); ++f)
    ASSERT_LT(scene.mesh.normal(f).dot(scene.mesh.centroid(f)), 0.0) << "face " << f;
  // An inscribed polyhedron with edges e <= 0.2 r misses at most about e^2 / 6 r^2 < 1% of 4 pi r^2.
  EXPECT_NEAR(scene.mesh.total_area(), 4 * std::numbers::pi, 0.01 * 4 * std::numbers::pi);
}

TEST(GoodScene, ParallelSquaresFaceEachOther) {
  const Scene scene = load(source / "tests/scenes/parallel_squares.json");
  const int emitter = material_index(scene, "emitter"), receiver = material_index(scene, "receiver");
  EXPECT_NEAR(material_area(scene, emitter), 1.0, 1e-9);
  EXPECT_NEAR(material_area(scene, receiver), 1.0, 1e-9);
  expect_normals(scene, emitter, {0, 0, 1});
  expect_normals(scene, receiver, {0, 0, -1});
  EXPECT_FALSE(scene.materials[receiver].emission.has_value());
}

TEST(GoodScene, PerpendicularSquaresShareAnEdge) {
  const Scene scene = load(source / "tests/scenes/perpendicular_squares.json");
  expect_normals(scene, material_index(scene, "emitter"), {0, 0, 1});
  expect_normals(scene, material_index(scene, "receiver"), {0, 1, 0});
  EXPECT_NEAR(scene.mesh.total_area(), 2.0, 1e-9);
}

TEST(GoodScene, CoaxialDisksFaceEachOther) {
  const Scene scene = load(source / "tests/scenes/coaxial_disks.json");
  const int emitter = material_index(scene, "emitter"), receiver = material_index(scene, "receiver");
  expect_normals(scene, emitter, {0, 0, 1});
  expect_normals(scene, receiver, {0, 0, -1});
  // A polygon with chords c <= 0.15 r misses about c^2 / 12 r^2 < 0.2% of pi r^2; allow 1%.
  EXPECT_NEAR(material_area(scene, emitter), std::numbers::pi, 0.01 * std::numbers::pi);
}

TEST(GoodScene, CornellBox) {
  const auto file = source / "examples/cornell_box/cornell_box.json";
  Diagnostics diagnostics;
  const Scene scene = load_scene(file, diagnostics);
  ASSERT_EQ(scene.materials.size(), 4u);
  const int light = material_index(scene, "light");
  // physics.md: the light is 343-213 x 227-332 mm.
  EXPECT_NEAR(material_area(scene, light), 0.130 * 0.105, 1e-9);
  expect_normals(scene, light, {0, -1, 0});
  ASSERT_TRUE(scene.materials[light].emission.has_value());
  // Scaled to the stated luminance; 1e-6 covers the 1 nm integration of the CIE tables.
  EXPECT_NEAR(spectrum_luminance(*scene.materials[light].emission), 10000.0, 1e-2);
  EXPECT_EQ(scene.materials[light].emission->extension(), Extension::Zero);
  const Spectrum& white = scene.materials[material_index(scene, "white")].reflectance;
  EXPECT_DOUBLE_EQ(white(400.0), 0.343);  // first row of cornell_box_reflectance.csv
  EXPECT_DOUBLE_EQ(white(300.0), 0.343);  // clamped below the data
  EXPECT_GE(scene.max_beta, 0.9 - 1e-9);
  EXPECT_NEAR(scene.mesh.face_count(), 1000, 0.05 * 1000);  // "patch_count": 1000
  EXPECT_EQ(scene.grid.bins(), 191) << "the default 2% bins over 0.9c's range";
  ASSERT_TRUE(scene.solver.refine_rounds && scene.solver.link_threshold);
  EXPECT_EQ(*scene.solver.refine_rounds, 3);
  EXPECT_DOUBLE_EQ(*scene.solver.link_threshold, 0.01);
  int extrapolated = 0;
  for (const std::string& w : scene.warnings) extrapolated += w.find("extrapolated") != std::string::npos;
  EXPECT_EQ(extrapolated, 4);  // white, green, red and the light: all measured on 400-700 nm
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(scene.source_hash, fnv1a_hex(bytes));
}

TEST(GoodScene, Fnv1aTestVectors) {
  // Reference values of the FNV-1a 64-bit hash (Fowler, Noll, Vo).
  EXPECT_EQ(fnv1a_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a_hex("foobar"), "85944171f73967e8");
}

TEST(GoodScene, NoEmitterIsAWarning) {
  Diagnostics diagnostics;
  const Scene scene = load_scene_text(R"({"format_version": 1, "meshing": {"patch_size": 0.5},
      "materials": {"grey": {"reflectance": 0.5}},
      "shapes": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "grey"}]})",
                                      "dark.json", ".", diagnostics);
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(scene.warnings[0],
            "dark.json:/materials: no shape has an emitting material: the result will be black");
}

TEST(GoodScene, TransformsApplyScaleThenRotateThenTranslate) {
  Diagnostics diagnostics;
  const Scene scene = load_scene_text(R"({"format_version": 1, "meshing": {"patch_size": 0},
      "materials": {"lamp": {"reflectance": 0, "emission": 1}},
      "shapes": [{"type": "rectangle", "corner": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0],
                  "material": "lamp", "transform": {"scale": [2, 3, 1],
                  "rotate": {"axis": [1, 0, 0], "angle_deg": 90}, "translate": [0, 0, 5]}}]})",
                                      "t.json", ".", diagnostics);
  // Scaled to 2 x 3 in xy, turned about x so that y goes to z, lifted by 5 in z.
  EXPECT_NEAR(scene.mesh.total_area(), 6.0, 1e-12);
  for (int v = 0; v < scene.mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p = scene.mesh.point(v);
    EXPECT_NEAR(p.y(), 0.0, 1e-12);
    EXPECT_GE(p.z(), 5.0 - 1e-12);
    EXPECT_LE(p.z(), 8.0 + 1e-12);
  }
  expect_normals(scene, 0, {0, -1, 0});
}

// load_scene with MeshingOptions replaces the file's "meshing" (patch_count 10000 in
// cornell_rgb.json) and keeps everything else.
TEST(GoodScene, MeshingOverrideReplacesTheFilesPatchCount) {
  Diagnostics diagnostics;
  MeshingOptions meshing;
  meshing.patch_count = 1000;
  const Scene scene = load_scene(source / "tests/scenes/cornell_rgb.json", diagnostics, meshing);
  // patch_count is met within 5% (MeshingOptions).
  EXPECT_NEAR(scene.mesh.face_count(), 1000, 50);
  EXPECT_EQ(scene.grid.bins(), 3);
  EXPECT_DOUBLE_EQ(scene.grid.min_nm(), 400.0);
  const Scene file_meshing = load(source / "tests/scenes/cornell_rgb.json");
  EXPECT_NEAR(file_meshing.mesh.face_count(), 3000, 150);  // the file says 3000
  // Same surfaces: equal areas but for the red wall, a non-planar quad (one corner is 3.2 mm off
  // the plane of the other three), whose remeshed chords differ by 1.5e-7 m^2 between the two meshes.
  EXPECT_NEAR(scene.mesh.total_area(), file_meshing.mesh.total_area(), 1e-6);

  Diagnostics refused;
  meshing.patch_count = -5;
  try {
    load_scene(source / "tests/scenes/cornell_rgb.json", refused, meshing);
    FAIL() << "a negative patch_count was accepted";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().error_count(), 1);
    for (const Diagnostic& d : e.diagnostics().all()) {
      if (d.severity != Diagnostic::Severity::Error) continue;
      EXPECT_NE(d.message.find("overridden patch_count -5"), std::string::npos) << d.format();
    }
  }
}

}  // namespace
}  // namespace relrad
