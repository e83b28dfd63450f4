// The accuracy pipeline on a real solve, and the regression bound of the Cornell box (3 bins,
// tests/scenes/cornell_rgb.json) at 1000 patches against its path-traced reference.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/solver.hpp"
#include "reference_points.hpp"
#include "view/scene_view.hpp"

namespace relrad {
namespace {

namespace fs = std::filesystem;

const fs::path scene_file = fs::path(RELRAD_SOURCE_DIR) / "tests/scenes/cornell_rgb.json";

Solution solve_cornell(int patch_count, const SolverOptions& options = {}) {
  Diagnostics diagnostics;
  MeshingOptions meshing;
  meshing.patch_count = patch_count;
  return solve_radiosity(load_scene(scene_file, diagnostics, meshing), options);
}

// Points sampled from a solution's own values, written and read back, give that solution zero
// error: this checks the locating, the file round trip and the formula together.
TEST(AccuracyPipeline, SelfReferenceGivesZeroError) {
  const Solution solution = solve_cornell(1000);
  const SceneView view(solution);
  const fs::path file = fs::temp_directory_path() / "relrad_test_self_reference.csv";
  for (SelfValues kind : {SelfValues::View, SelfValues::Element}) {
    const bool shown = kind == SelfValues::View;
    SCOPED_TRACE(shown ? "vertex reconstruction" : "element values");
    write_reference(file, sample_self_reference(view, 2000, 1, scene_file.string(), "", kind));
    const ReferenceFile reference = read_reference(file);
    ASSERT_GE(reference.points.size(), 1990u);  // per-surface rounding of 2000
    const PointValues values = evaluate_at_points(view, reference);
    // Every point lies on the mesh it is looked up in: the 2e-5 m ray finds each one.
    EXPECT_EQ(values.longer_ray, 0);
    EXPECT_EQ(values.nearest_face, 0);
    // The view values differ only by the 9-digit print of positions and values and by float
    // barycentrics (3e-8 m at 0.5 m moves a value by ~1e-6 relative at the steepest gradients).
    // Element values: each point is evaluated on the face it was sampled on, unless it lies
    // within float precision of an edge (deterministic here: one such point of ~2000 would
    // add ~0.007).
    EXPECT_LT(relative_l2_error(reference, shown ? values.view : values.element), 1e-5);
    // And the other kind is not the same: the measure tells element values from the view's.
    EXPECT_GT(relative_l2_error(reference, shown ? values.element : values.view), 0.01);
    for (const ReferencePoint& p : reference.points)  // the walls are 0.55 m squares
      ASSERT_LE(p.edge_m, 0.28) << p.line;
  }
  fs::remove(file);
}

// A point off the solution's surfaces is refused, naming its line.
TEST(AccuracyPipeline, UnknownSurfaceIsRefusedNamingTheLine) {
  const Solution solution = solve_cornell(300);
  const SceneView view(solution);
  ReferenceFile reference = sample_self_reference(view, 50, 1, "test", "test");
  reference.file = "ref.csv";
  reference.points[3].surface = "sofa";
  reference.points[3].line = 12;
  try {
    evaluate_at_points(view, reference);
    FAIL() << "no error";
  } catch (const ReferenceError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("ref.csv:12: surface \"sofa\"", 0), 0u) << e.what();
  }
}

// The path-traced reference (tests/bench/make_reference.cpp); RELRAD_ACCURACY_REFERENCE names
// another file of the same scene for local checks.
fs::path reference_file() {
  if (const char* env = std::getenv("RELRAD_ACCURACY_REFERENCE")) return env;
  return fs::path(RELRAD_SOURCE_DIR) / "tests/scenes/reference/cornell_rgb.csv";
}

// Bounds on the relative L2 error against the committed path-traced reference
// (tests/scenes/reference/cornell_rgb.csv, noise_rel_l2 0.0014), default solver, seed 1,
// measured with bench_accuracy tests/scenes/reference/cornell_rgb.csv tests/scenes/cornell_rgb.json
// SETTING,seed=N for N = 1-8. Margin: 3x the range over those seeds (a change that only
// reshuffles the random streams moves the error like a new seed does); the reference's noise
// enters as sqrt(e^2 + noise^2) - e, about 2e-5 at e ~ 0.05. A solver change that lowers an
// error should lower its bound with it.
// Bound = seed 1's error + 3x the range. Measured with the radiosity-weighted cluster links,
// the corrected vertex reconstruction (session 11) and the area-weighted element marks, against
// the file with the lit and clear_m columns (session 12; its noise 0.00137):
// patch_count=1000: seed 1 0.0987, seeds 0.0987-0.0996.
constexpr double element_error_bound = 0.101;
// What view shows there, with the corner irradiances (session 19; 0.084 before them): seed 1
// 0.0534, seeds 0.0529-0.0535.
constexpr double view_error_bound = 0.0552;
// patch_count=1000,refine_rounds=2 (about 6,400 elements: the area-weighted marks split
// fewer than the 9,200 before): element values seed 1 0.0295, seeds 0.0294-0.0300 (bound by
// the rule 0.0313); what view shows seed 1 0.0131, seeds 0.0124-0.0133 (by the rule 0.0158;
// the bound stays at 0.015, set when it was 0.0125 at 9,200 elements). With the corner
// irradiances (session 19) view seed 1 0.0114, seeds 0.0108-0.0120: by the rule 0.0150 again.
constexpr double refined_element_error_bound = 0.032;
constexpr double refined_view_error_bound = 0.015;

TEST(CornellAccuracy, ElementErrorAt1000PatchesWithinBound) {
  const fs::path file = reference_file();
  const ReferenceFile reference = read_reference(file);
  const Solution solution = solve_cornell(1000);
  const SceneView view(solution);
  const PointValues values = evaluate_at_points(view, reference);
  const double e = relative_l2_error(reference, values.element);
  std::printf("%d faces, %zu points (%d longer ray, %d nearest face): element error %.4f, "
              "view %.4f; interior %.4f, %.4f; reference noise %g\n",
              solution.scene.mesh.face_count(), reference.points.size(), values.longer_ray,
              values.nearest_face, e, relative_l2_error(reference, values.view),
              relative_l2_error(reference, values.element, smooth_interior_edge_m),
              relative_l2_error(reference, values.view, smooth_interior_edge_m),
              reference.noise_rel_l2);
  for (const SurfaceBias& s : surface_bias(reference, values.element))
    std::printf("  %-22s solver / reference mean %.4f\n", s.surface.c_str(), s.ratio());
  // Points the rays miss are fine in number (the red wall is not planar, so a coarse mesh of it
  // is up to 0.1 mm off a fine one), but more than 5% would mean a different geometry.
  EXPECT_LT(values.nearest_face, static_cast<int>(reference.points.size() / 20));
  EXPECT_LE(e, element_error_bound);
  EXPECT_LE(relative_l2_error(reference, values.view), view_error_bound);
}

TEST(CornellAccuracy, SubdividedErrorWithinBound) {
  const ReferenceFile reference = read_reference(reference_file());
  SolverOptions options;
  options.refine_rounds = 2;
  const Solution solution = solve_cornell(1000, options);
  const SceneView view(solution);
  const PointValues values = evaluate_at_points(view, reference);
  const double e = relative_l2_error(reference, values.element);
  const double v = relative_l2_error(reference, values.view);
  std::printf("%d elements from 1000 patches: element error %.4f, view %.4f\n",
              solution.scene.mesh.face_count(), e, v);
  EXPECT_GT(solution.scene.mesh.face_count(), 2000);
  EXPECT_LE(e, refined_element_error_bound);
  EXPECT_LE(v, refined_view_error_bound);
}

}  // namespace
}  // namespace relrad
