// OBJ groups, polygons and the other formats through io/mesh_reader.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/mesh_reader.hpp"

namespace relrad {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("relrad_test_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(MeshReader, SplitsObjGroupsAndDropsTheirUnusedVertices) {
  const auto path = std::filesystem::path(RELRAD_SOURCE_DIR) / "tests/scenes/bad/meshes/two_groups.obj";
  Diagnostics d;
  const auto parts = read_mesh_file(path, "two_groups.obj", d);
  EXPECT_FALSE(d.has_errors());
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].name, "a");
  EXPECT_EQ(parts[1].name, "b");
  for (const MeshPart& p : parts) {
    EXPECT_EQ(p.mesh.n_faces(), 1u);
    EXPECT_EQ(p.mesh.n_vertices(), 3u);
  }
}

TEST(MeshReader, TriangulatesPolygonsAndKeepsRelativeIndices) {
  // Group "first" is a quad by absolute indices; "second" a quad by negative (relative) indices
  // that refer to the four vertices just before it.
  const auto path = write_temp("rel.obj",
                               "g first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
                               "g second\nv 0 0 2\nv 1 0 2\nv 1 1 2\nv 0 1 2\nf -4 -3 -2 -1\n");
  Diagnostics d;
  const auto parts = read_mesh_file(path, "rel.obj", d);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].mesh.n_faces(), 2u);
  EXPECT_EQ(parts[1].mesh.n_faces(), 2u);
  for (const auto v : parts[1].mesh.vertices()) EXPECT_EQ(parts[1].mesh.point(v)[2], 2.0);
  for (const auto v : parts[0].mesh.vertices()) EXPECT_EQ(parts[0].mesh.point(v)[2], 0.0);
}

TEST(MeshReader, ReadsOffAndAsciiPly) {
  const auto off = write_temp("t.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  const auto ply = write_temp("t.ply",
                              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 1\n"
                              "property list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  Diagnostics d;
  const auto a = read_mesh_file(off, "t.off", d);
  const auto b = read_mesh_file(ply, "t.ply", d);
  EXPECT_FALSE(d.has_errors());
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].mesh.n_faces(), 2u);
  EXPECT_EQ(b[0].mesh.n_faces(), 1u);
  EXPECT_EQ(a[0].name, "");
}

TEST(MeshReader, WarnsAboutFacesOpenMeshCannotAdd) {
  // The second triangle names a vertex the file does not have.
  const auto path = write_temp("nm.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 9\n");
  Diagnostics d;
  const auto parts = read_mesh_file(path, "nm.obj", d);
  EXPECT_FALSE(d.has_errors());
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].mesh.n_faces(), 1u);
  ASSERT_EQ(d.all().size(), 1u);
  EXPECT_TRUE(d.all()[0].message.starts_with("group \"default\": 1 of 2 triangles could not be added"))
      << d.all()[0].message;
}

}  // namespace
}  // namespace relrad
