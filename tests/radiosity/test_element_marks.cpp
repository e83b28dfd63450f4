// The a-posteriori element criterion (radiosity/element_marks.hpp): jumps across shared edges,
// variation inside elements, and the penumbra marks of a solve's subdivision round.
#include <gtest/gtest.h>

#include "mesh/patch_mesh.hpp"
#include "radiosity/element_marks.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

// Two triangles sharing the diagonal of a unit square (bounding-box diagonals 1.414 m), and a
// third, separate triangle of its own surface (it shares no edge: never a neighbour).
PatchMesh mesh() {
  TriMesh square, apart;
  const auto a = square.add_vertex({0, 0, 0}), b = square.add_vertex({1, 0, 0}),
             c = square.add_vertex({1, 1, 0}), d = square.add_vertex({0, 1, 0});
  square.add_face(a, b, c);
  square.add_face(a, c, d);
  apart.add_face(apart.add_vertex({1, 0, 0}), apart.add_vertex({2, 0, 0}),
                 apart.add_vertex({1, 1, 0}));
  PatchMesh m;
  m.append(square, 0, "square");
  m.append(apart, 0, "apart");
  return m;
}

TEST(ElementMarks, JumpAcrossASharedEdgeMarksBothSides) {
  const PatchMesh m = mesh();
  const std::vector<double> b{1.0, 3.0, 100.0};  // W m^-2
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.5, 0.0), (std::vector<unsigned char>{1, 1, 0}))
      << "the separate triangle's 97 W m^-2 difference is across no shared edge";
  EXPECT_EQ(mark_radiosity_jumps(m, b, 2.0, 0.0), (std::vector<unsigned char>{0, 0, 0}))
      << "a jump equal to the threshold is not above it";
}

TEST(ElementMarks, AreaWeightingScalesTheJumpBySqrtOfTheAreaShare) {
  const PatchMesh m = mesh();  // the square's two faces are 0.5 m^2 each
  const std::vector<double> b{1.0, 3.0, 100.0};
  const std::vector<unsigned char> none{0, 0, 0}, both{1, 1, 0};
  // Reference area 2 m^2: the 2 W m^-2 jump counts 2 sqrt(0.25) = 1.
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.5, 0.0, {}, 2.0), none);
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.9, 0.0, {}, 2.0), both);
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.5, 0.0, {}, 0.5), both) << "the faces' own area: x 1";
  // Reference area 0.125 m^2: faces larger than it count more, x 2.
  EXPECT_EQ(mark_radiosity_jumps(m, b, 3.0, 0.0, {}, 0.125), both);
  EXPECT_EQ(mark_radiosity_jumps(m, b, 4.0, 0.0, {}, 0.125), none);
  // The variation inside a face is weighted too.
  const std::vector<double> flat{1.0, 1.0, 1.0}, within{2.0, 0.0, 0.0};
  EXPECT_EQ(mark_radiosity_jumps(m, flat, 1.5, 0.0, within, 2.0), none);
  EXPECT_EQ(mark_radiosity_jumps(m, flat, 1.5, 0.0, within, 0.5),
            (std::vector<unsigned char>{1, 0, 0}));
}

TEST(ElementMarks, ElementsBelowTheSmallestSizeStay) {
  const PatchMesh m = mesh();
  const std::vector<double> b{0.0, 10.0, 0.0};
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.0, 1.5), (std::vector<unsigned char>{0, 0, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.0, 1.4), (std::vector<unsigned char>{1, 1, 0}));
}

TEST(ElementMarks, AJumpOf4PowerLTimesTheThresholdAsksForLPlusOneSplits) {
  const PatchMesh m = mesh();
  // Jump 2 W m^-2 against thresholds: above 1x -> 1 split, above 4x -> 2, above 16x -> 3.
  const std::vector<double> b{1.0, 3.0, 100.0};
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.5, 0.0, {}, 0.0, 3), (std::vector<unsigned char>{1, 1, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.45, 0.0, {}, 0.0, 3), (std::vector<unsigned char>{2, 2, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.5, 0.0, {}, 0.0, 3), (std::vector<unsigned char>{1, 1, 0}))
      << "a jump of exactly 4x the threshold is not above it";
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.1, 0.0, {}, 0.0, 3), (std::vector<unsigned char>{3, 3, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.1, 0.0, {}, 0.0, 2), (std::vector<unsigned char>{2, 2, 0}))
      << "at most max_levels";
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.1, 0.0), (std::vector<unsigned char>{1, 1, 0}))
      << "one split by default";
  // Each split halves the 1.414 m diagonal: a second split needs 0.707 m >= the smallest size.
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.1, 0.7, {}, 0.0, 3), (std::vector<unsigned char>{2, 2, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 0.1, 0.8, {}, 0.0, 3), (std::vector<unsigned char>{1, 1, 0}));
}

TEST(ElementMarks, VariationInsideIsTheLargerOfFalloffAndPenumbraTimesReflectance) {
  const PatchMesh m = mesh();  // bounding-box diagonals sqrt(2) m each
  const std::vector<double> gradient{1.0, 1.0, 0.0}, penumbra{0.0, 3.0, 2.0}, rho{0.5, 0.5, 0.25};
  const std::vector<double> both = variation_across(m, gradient, penumbra, rho);
  ASSERT_EQ(both.size(), 3u);
  EXPECT_NEAR(both[0], 0.5 * std::sqrt(2.0), 1e-12) << "the falloff over the diagonal";
  EXPECT_NEAR(both[1], 0.5 * 3.0, 1e-12) << "the penumbra, larger here";
  EXPECT_NEAR(both[2], 0.25 * 2.0, 1e-12);
  EXPECT_NEAR(variation_across(m, {}, penumbra, rho)[0], 0.0, 1e-12);
  EXPECT_NEAR(variation_across(m, gradient, {}, rho)[1], 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(variation_across(m, {}, {}, rho).empty());
}

// A 1 m floor of two triangles split along x = z, half in the shadow of a plate 2 cm above it
// that covers x + z < 1, under a 1 m lamp 1 m up. The x <-> z mirror maps each triangle onto
// the other and keeps the shadow, so both are half lit and their values agree: no jump shows
// the shadow edge that crosses both. Neither neighbours nor the kernel's falloff (off here)
// see it; the floor's partly visible links to the lamp do.
Scene half_shadowed_floor() {
  using V = Eigen::Vector3d;
  TriMesh floor, plate;
  const auto a = floor.add_vertex({0, 0, 0}), b = floor.add_vertex({1, 0, 0}),
             c = floor.add_vertex({1, 0, 1}), d = floor.add_vertex({0, 0, 1});
  floor.add_face(a, c, b);  // facing +y
  floor.add_face(a, d, c);
  const double h = 0.02;
  plate.add_face(plate.add_vertex({-1, h, -1}), plate.add_vertex({-1, h, 2}),
                 plate.add_vertex({2, h, -1}));  // facing +y, its hypotenuse on x + z = 1
  std::vector<Surface> surfaces;
  surfaces.push_back(test::surface(floor, 0, 0.0, "floor"));
  surfaces.push_back(test::surface(plate, 0, 0.0, "plate"));
  surfaces.push_back(test::surface(make_rectangle(V(0, 1, 0), V(1, 0, 0), V(0, 0, 1)), 1, 0.0, "lamp"));
  return test::make_scene(std::move(surfaces), {test::material(0.5), test::material(0.0, 10.0)});
}

int faces_of(const Solution& s, int surface) {
  int n = 0;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) n += s.scene.mesh.surface(f) == surface;
  return n;
}

TEST(ElementMarks, AShadowEdgeThatNoNeighbourShowsSplitsThePenumbra) {
  SolverOptions options;
  options.threads = 2;
  options.refine_rounds = 1;
  options.gradient_marks = false;
  // 256 rays per link: each floor triangle's half visibility to 3% (binomial), so that the two
  // values (about 150 W m^-2; the lamp 955 W m^-2) differ by well under the jump threshold:
  // 0.15 x the scene's mean radiosity (955 W over 6.5 m^2 at mean reflectance 0.42: 253 W
  // m^-2), 38 W m^-2. The penumbra, reflected, is about 0.5 x 0.2 x 955 = 95 W m^-2, over it.
  options.shadow_rays = 256;
  options.element_epsilon = 0.15;
  const Scene scene = half_shadowed_floor();
  const Solution with = solve_radiosity(scene, options);
  options.penumbra_marks = false;
  const Solution without = solve_radiosity(scene, options);
  EXPECT_EQ(faces_of(without, 0), 2) << "no jump between the two halves-lit triangles";
  EXPECT_GE(faces_of(with, 0), 8) << "both floor triangles split";
  EXPECT_EQ(faces_of(with, 1), 1) << "the plate sees the whole lamp";
  EXPECT_EQ(faces_of(with, 2), 2) << "the lamp reflects nothing";
}

}  // namespace
}  // namespace relrad
