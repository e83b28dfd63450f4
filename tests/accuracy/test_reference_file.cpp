// The reference CSV reader, the error measures on a synthetic case with a known answer, and the
// benchmark's setting parser (tests/support).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "accuracy_setting.hpp"
#include "reference_points.hpp"

namespace relrad {
namespace {

const std::string header =
    "# relrad path-traced reference (tests/bench/make_reference.cpp)\n"   // 1
    "# scene: tests/scenes/cornell_rgb.json\n"                            // 2
    "# points: 2, paths_per_point: 64, seed: 1, total_paths: 128, seconds: 0.5\n"  // 3
    "# noise_rel_l2: 0.0015\n"                                            // 4
    "# bins: 2\n"                                                         // 5
    "# bin_edges_nm: 400 500 700\n"                                       // 6
    "surface,x_m,y_m,z_m,nx,ny,nz,weight_m2,edge_m,rel_se,B0,B1\n";       // 7
// Two points with a known error against values_s below (lines 8 and 9).
const std::string rows =
    "a,0.1,0,0.2,0,1,0,1,0.01,0.002,1,1\n"
    "b,0.3,0,0.2,0,1,0,3,0.1,0.002,2,0\n";

ReferenceFile parse(const std::string& text) {
  std::istringstream in(text);
  return parse_reference(in, "x.csv");
}

// The message of the ReferenceError that parsing text throws ("" if none).
std::string refusal(const std::string& text) {
  try {
    parse(text);
  } catch (const ReferenceError& e) {
    return e.what();
  }
  return "";
}

TEST(ReferenceFile, ReadsHeaderAndRows) {
  const ReferenceFile r = parse(header + rows);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(r.bins(), 2);
  EXPECT_DOUBLE_EQ(r.noise_rel_l2, 0.0015);
  EXPECT_EQ(r.value("scene"), "tests/scenes/cornell_rgb.json");
  EXPECT_EQ(r.value("paths_per_point"), "64");
  EXPECT_EQ(r.comments[0], "relrad path-traced reference (tests/bench/make_reference.cpp)");
  EXPECT_DOUBLE_EQ(r.bin_widths()[0], 100.0);
  EXPECT_DOUBLE_EQ(r.bin_widths()[1], 200.0);
  const ReferencePoint& b = r.points[1];
  EXPECT_EQ(b.surface, "b");
  EXPECT_EQ(b.line, 9);
  EXPECT_DOUBLE_EQ(b.position.x(), 0.3);
  EXPECT_DOUBLE_EQ(b.weight_m2, 3.0);
  EXPECT_DOUBLE_EQ(b.edge_m, 0.1);
  EXPECT_DOUBLE_EQ(b.reflected[0], 2.0);
}

TEST(ReferenceFile, CrlfAndTrailingBlankLinesAreRead) {
  std::string text;
  for (char c : header + rows + "\n\n") text += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(parse(text).points.size(), 2u);
}

TEST(ReferenceFile, ClosedSurfaceHasEdgeDistanceInfinityOnlyThere) {
  // A closed surface (a book) has no boundary edge: make_reference writes edge_m "inf".
  const std::string book = "book,0.1,0,0.2,0,1,0,1,inf,0.002,1,1\n";
  const ReferenceFile r = parse(header + book + book);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_TRUE(std::isinf(r.points[0].edge_m));
  EXPECT_THROW(parse(header + book + "book,0.1,0,0.2,0,1,0,1,0.1,inf,1,1\n"), ReferenceError)
      << "rel_se";
  EXPECT_THROW(parse(header + book + "book,0.1,0,0.2,0,1,0,1,-inf,0.002,1,1\n"), ReferenceError);
}

// make_reference's files have lit and clear_m after rel_se; older ones (above) do not.
TEST(ReferenceFile, LitAndClearanceColumnsAreReadAndChecked) {
  std::string with = header;
  with.replace(with.find("rel_se,"), 7, "rel_se,lit,clear_m,");
  const std::string a = "a,0.1,0,0.2,0,1,0,1,0.1,0.002,1,0.2,1,1\n";
  const ReferenceFile r = parse(with + a + "b,0.3,0,0.2,0,1,0,3,0.1,0.002,0.5,inf,2,0\n");
  ASSERT_TRUE(r.has_surroundings);
  EXPECT_DOUBLE_EQ(r.points[0].lit, 1.0);
  EXPECT_DOUBLE_EQ(r.points[0].clear_m, 0.2);
  EXPECT_DOUBLE_EQ(r.points[0].reflected[1], 1.0);
  EXPECT_TRUE(std::isinf(r.points[1].clear_m));
  EXPECT_TRUE(is_smooth(r.points[0]));
  EXPECT_FALSE(is_smooth(r.points[1])) << "a penumbra (lit 0.5)";
  EXPECT_FALSE(is_smooth(parse(with + "a,0.1,0,0.2,0,1,0,1,0.1,0.002,0,0.04,1,1\n" + a).points[0]))
      << "4 cm from another surface";
  EXPECT_TRUE(is_smooth(parse(with + "a,0.1,0,0.2,0,1,0,1,0.1,0.002,0,0.05,1,1\n" + a).points[0]))
      << "in full shadow";
  EXPECT_FALSE(parse(header + rows).has_surroundings);
  EXPECT_FALSE(is_smooth(parse(header + rows).points[1])) << "no columns: no smooth parts";
  EXPECT_NE(refusal(with + "a,0.1,0,0.2,0,1,0,1,0.1,0.002,1.5,0.2,1,1\n" + a).find("x.csv:8: lit"),
            std::string::npos);
  EXPECT_NE(refusal(with + "a,0.1,0,0.2,0,1,0,1,0.1,0.002,1,1,1\n" + a).find("expected 14 fields"),
            std::string::npos);
  EXPECT_NE(refusal(with + "a,0.1,0,0.2,0,1,0,1,0.1,0.002,1,-inf,1,1\n" + a).find("clear_m"),
            std::string::npos);
}

TEST(ReferenceFile, MalformedFilesAreRefusedNamingFileAndLine) {
  struct Case {
    std::string text, place, words;
  };
  const Case cases[] = {
      {header + "a,0.1,0,0.2,0,1,0,1,0.01,0.002,1,x\n" + rows, "x.csv:8:", "B1"},
      {header + "a,0.1,0,0.2,0,1,0,1,0.01,0.002,1\n", "x.csv:8:", "expected 12 fields"},
      {header + rows.substr(0, rows.find('\n') + 1) + "b,0.3,0,0.2,0,1,0,3,0.1,0.002,2,nan\n",
       "x.csv:9:", "finite"},
      {header + "a,0.1,0,0.2,0,2,0,1,0.01,0.002,1,1\n", "x.csv:8:", "unit vector"},
      {header + "a,0.1,0,0.2,0,1,0,0,0.01,0.002,1,1\n", "x.csv:8:", "weight_m2"},
      {header + "a,0.1,0,0.2,0,1,0,1,0.01,0.002,-1,1\n", "x.csv:8:", "negative"},
      {header + rows.substr(0, rows.find('\n') + 1), "x.csv:3:", "truncated"},
      {"# bins: 2\n# bin_edges_nm: 400 500\nsurface\n", "x.csv:2:", "needs 3"},
      {"# bins: 2\n# bin_edges_nm: 400 700 500\nsurface\n", "x.csv:2:", "increasing"},
      {"# bin_edges_nm: 400 500 700\nsurface\n", "x.csv:2:", "bins"},
      {"# bins: 1\n# bin_edges_nm: 400 700\nsurface,x_m,y_m,z,nx\n", "x.csv:3:", "\"z_m\""},
      {"# bins: 1\n# bin_edges_nm: 400 700\n"
       "surface,x_m,y_m,z_m,nx,ny,nz,weight_m2,edge_m,rel_se,B0,B1\n", "x.csv:3:", "columns"},
      {"# bins: 1\n# bin_edges_nm: 400 700\n", "x.csv:2:", "no column line"},
      {header, "x.csv:7:", "no points"},
  };
  for (const Case& c : cases) {
    const std::string message = refusal(c.text);
    EXPECT_EQ(message.rfind(c.place, 0), 0u) << c.text << "\n-> " << message;
    EXPECT_NE(message.find(c.words), std::string::npos) << c.text << "\n-> " << message;
  }
}

TEST(ReferenceFile, MissingFileIsRefusedByName) {
  try {
    read_reference("/nonexistent/ref.csv");
    FAIL() << "no error";
  } catch (const ReferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ref.csv: cannot open"), std::string::npos);
  }
}

TEST(ReferenceFile, GridMustMatch) {
  // relrad's grids are log-spaced: 400-700 nm in 2 bins has edges 400, 529.150262, 700 nm.
  const ReferenceFile linear = parse(header + rows);
  std::string text = header + rows;
  text.replace(text.find("400 500 700"), 11, "400 529.15 700");  // 5 digits: 2e-6 relative
  const ReferenceFile logarithmic = parse(text);
  EXPECT_NO_THROW(check_grid(logarithmic, WavelengthGrid(400.0, 700.0, 2)));
  EXPECT_THROW(check_grid(logarithmic, WavelengthGrid(400.0, 700.0, 3)), ReferenceError);
  EXPECT_THROW(check_grid(logarithmic, WavelengthGrid(400.0, 710.0, 2)), ReferenceError);
  try {
    check_grid(linear, WavelengthGrid(400.0, 700.0, 2));
    FAIL() << "a linear grid passed for a log one";
  } catch (const ReferenceError& e) {
    EXPECT_NE(std::string(e.what()).find("529.15"), std::string::npos) << e.what();
  }
}

// Worked by hand: widths 100 and 200 nm; point a (w 1, edge 0.01) R = (1, 1), S = (1.1, 1);
// point b (w 3, edge 0.1) R = (2, 0), S = (2, 0.5).
//   num = 1 (100 0.1^2) + 3 (200 0.5^2) = 1 + 150;  den = 1 (100 + 200) + 3 (100 4) = 1500
//   e = sqrt(151 / 1500); interior (edge >= 0.05: b only) sqrt(150 / 1200).
// Bias: a 310 / 300, b (200 + 100) / 200 = 1.5 (the worst). Double rounding only: 1e-12.
TEST(AccuracyMeasure, KnownAnswerOnTwoPoints) {
  const ReferenceFile r = parse(header + rows);
  Eigen::MatrixXd s(2, 2);
  s << 1.1, 1, 2, 0.5;
  EXPECT_NEAR(relative_l2_error(r, s), std::sqrt(151.0 / 1500.0), 1e-12);
  EXPECT_NEAR(relative_l2_error(r, s, smooth_interior_edge_m), std::sqrt(150.0 / 1200.0), 1e-12);
  EXPECT_TRUE(std::isnan(relative_l2_error(r, s, 1.0))) << "no point 1 m from an edge";
  const std::vector<SurfaceBias> bias = surface_bias(r, s);
  ASSERT_EQ(bias.size(), 2u);
  EXPECT_EQ(bias[0].surface, "a");
  EXPECT_NEAR(bias[0].ratio(), 310.0 / 300.0, 1e-12);
  EXPECT_NEAR(bias[1].reference_w_m2, 200.0, 1e-12);
  EXPECT_NEAR(bias[1].ratio(), 1.5, 1e-12);
  EXPECT_EQ(worst_surface(bias).surface, "b");
  EXPECT_EQ(bias[1].smooth_points, 0) << "no lit and clear_m columns";
  EXPECT_TRUE(std::isnan(bias[1].smooth_error));
  // With the columns, b (lit 1, 1 m clear) is smooth and a (edge 0.01 m) is not: b's error
  // alone, sqrt(150 / 1200), overall and on its surface.
  std::string with = header + rows;
  with.replace(with.find("rel_se,"), 7, "rel_se,lit,clear_m,");
  with.replace(with.find("0.002,1,1\n"), 10, "0.002,1,1,1,1\n");
  with.replace(with.find("0.002,2,0\n"), 10, "0.002,1,1,2,0\n");
  const ReferenceFile lit = parse(with);
  EXPECT_NEAR(relative_l2_error(lit, s, is_smooth), std::sqrt(150.0 / 1200.0), 1e-12);
  const std::vector<SurfaceBias> smooth = surface_bias(lit, s);
  EXPECT_EQ(smooth[0].smooth_points, 0);
  EXPECT_EQ(smooth[1].smooth_points, 1);
  EXPECT_NEAR(smooth[1].smooth_error, std::sqrt(150.0 / 1200.0), 1e-12);
  Eigen::MatrixXd exact(2, 2);
  exact << 1, 1, 2, 0;
  EXPECT_EQ(relative_l2_error(r, exact), 0.0);
}

TEST(AccuracySetting, KeysSetMeshingAndSolverFields) {
  const AccuracySetting s = parse_setting(
      "patch_count=3000,epsilon=0.002,shadow_rays=8,threads=2,variation_weighted=1,seed=7,"
      "refine_passes=1,first_pass_factor=4,tolerance=1e-5");
  ASSERT_TRUE(s.meshing.has_value());
  EXPECT_EQ(s.meshing->patch_count, 3000);
  EXPECT_DOUBLE_EQ(s.meshing->sharp_angle_deg, MeshingOptions{}.sharp_angle_deg);
  EXPECT_DOUBLE_EQ(s.solver.refine_epsilon, 0.002);
  EXPECT_EQ(s.solver.shadow_rays, 8);
  EXPECT_EQ(s.solver.threads, 2);
  EXPECT_TRUE(s.solver.variation_weighted);
  EXPECT_EQ(s.solver.seed, 7u);
  EXPECT_EQ(s.solver.refine_passes, 1);
  EXPECT_DOUBLE_EQ(s.solver.first_pass_factor, 4.0);
  EXPECT_DOUBLE_EQ(s.solver.tolerance, 1e-5);
  EXPECT_FALSE(parse_setting("").meshing.has_value()) << "no key: the scene's own meshing";
  EXPECT_FALSE(parse_setting("shadow_rays=2").meshing.has_value());
}

// scene_solver=1 measures what relrad solve runs: the scene file's "solver" section, under the
// setting's own keys (by either of their names); without it the file's section is ignored.
TEST(AccuracySetting, SceneSolverTakesTheFilesSettingsUnderTheGivenKeys) {
  SceneSolverSettings file;
  file.link_threshold = 0.03;
  file.emitter_link_threshold = 0.009;
  file.refine_rounds = 1;
  file.refine_jump = 0.2;
  file.area_weighted_links = true;
  const SolverOptions plain = parse_setting("threads=2").solver_for(file);
  EXPECT_DOUBLE_EQ(plain.refine_epsilon, SolverOptions{}.refine_epsilon);
  EXPECT_EQ(plain.refine_rounds, SolverOptions{}.refine_rounds);
  const SolverOptions scene = parse_setting("scene_solver=1,threads=2").solver_for(file);
  EXPECT_DOUBLE_EQ(scene.refine_epsilon, 0.03);
  EXPECT_DOUBLE_EQ(scene.emitter_epsilon, 0.009);
  EXPECT_EQ(scene.refine_rounds, 1);
  EXPECT_DOUBLE_EQ(scene.element_epsilon, 0.2);
  EXPECT_TRUE(scene.area_weighted_links);
  EXPECT_EQ(scene.threads, 2);
  const SolverOptions over =
      parse_setting("scene_solver=1,refine_epsilon=0.01,element_epsilon=0.5,area_links=0")
          .solver_for(file);
  EXPECT_DOUBLE_EQ(over.refine_epsilon, 0.01);
  EXPECT_DOUBLE_EQ(over.element_epsilon, 0.5);
  EXPECT_FALSE(over.area_weighted_links);
  EXPECT_DOUBLE_EQ(over.emitter_epsilon, 0.009) << "not given: the file's";
  EXPECT_EQ(over.refine_rounds, 1);
}

TEST(AccuracySetting, BadSettingsAreRefusedNamingTheKey) {
  auto message = [](const std::string& text) -> std::string {
    try {
      parse_setting(text);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message("patch_count=3000,epsilno=0.1").find("unknown setting \"epsilno\""),
            std::string::npos);
  EXPECT_NE(message("shadow_rays=4.5").find("shadow_rays"), std::string::npos);
  EXPECT_NE(message("epsilon=").find("epsilon"), std::string::npos);
  EXPECT_NE(message("variation_weighted=2").find("variation_weighted"), std::string::npos);
  EXPECT_NE(message("threads").find("key=value"), std::string::npos);
}

}  // namespace
}  // namespace relrad
