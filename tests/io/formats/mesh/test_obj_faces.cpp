// OBJ face lines as the pre-OpenMesh check reads them (io/formats/mesh/mesh_reader.cpp valid_corner): every
// corner form of the format is accepted, a trailing comment is not a corner, and a corner
// without a vertex index (OpenMesh 9 asserts on it, found by fuzz_mesh) is an error naming the
// file and line.
#include <gtest/gtest.h>

#include <sstream>

#include "io/formats/mesh/mesh_reader.hpp"
#include "test_robust_support.hpp"

namespace relrad {
namespace {

using namespace robust;

std::string printed(const Diagnostics& d) {
  std::ostringstream out;
  d.print(out);
  return out.str();
}

std::vector<MeshPart> read_obj_text(const std::string& text, Diagnostics& d) {
  const TempFolder folder("obj-faces");
  write_bytes(folder.path / "faces.obj", text);
  return read_mesh_file(folder.path / "faces.obj", "faces.obj", d);
}

TEST(ObjFaces, AcceptsEveryCornerFormAndTrailingComments) {
  // Corners "i", "i/t", "i//n", "i/t/n" and negative (relative) indices; one triangle a line.
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1 2 3 # first\nf 2/1 4/1 3/1\nf 1//1 2//1 4//1\nf -4/1/1 -2/1/1 -1/1/1\n";
  Diagnostics d;
  const auto parts = read_obj_text(text, d);
  EXPECT_FALSE(d.has_errors()) << printed(d);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].mesh.n_faces(), 4u);
}

TEST(ObjFaces, CornerWithoutVertexIndexIsAnErrorOnItsLine) {
  for (const std::string face : {"f /7 2 3", "f 1 x 3", "f 0 1 2", "f 1 2"}) {
    SCOPED_TRACE(face);
    Diagnostics d;
    const auto parts = read_obj_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + face + "\n", d);
    EXPECT_TRUE(parts.empty());
    ASSERT_TRUE(d.has_errors());
    EXPECT_NE(printed(d).find("faces.obj:4"), std::string::npos) << printed(d);
  }
}

}  // namespace
}  // namespace relrad
