// The a-posteriori element criterion (radiosity/element_marks.hpp): jumps across shared edges.
#include <gtest/gtest.h>

#include "mesh/patch_mesh.hpp"
#include "radiosity/element_marks.hpp"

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

TEST(ElementMarks, ElementsBelowTheSmallestSizeStay) {
  const PatchMesh m = mesh();
  const std::vector<double> b{0.0, 10.0, 0.0};
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.0, 1.5), (std::vector<unsigned char>{0, 0, 0}));
  EXPECT_EQ(mark_radiosity_jumps(m, b, 1.0, 1.4), (std::vector<unsigned char>{1, 1, 0}));
}

}  // namespace
}  // namespace relrad
