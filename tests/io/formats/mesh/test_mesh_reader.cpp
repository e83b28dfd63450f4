// OBJ groups, polygons and the other formats through io/mesh_reader.
#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "io/formats/mesh/mesh_reader.hpp"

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

TEST(MeshReader, ReadsBinaryAndColouredOff) {
  // The OFF check walks files the way OpenMesh reads them, so it must accept what OpenMesh
  // writes in BINARY, and text COFF with per-vertex and per-face colours and a quad.
  TriMesh square;
  const auto a = square.add_vertex({0, 0, 0}), b = square.add_vertex({1, 0, 0});
  const auto c = square.add_vertex({1, 1, 0}), e = square.add_vertex({0, 1, 0});
  square.add_face(a, b, c);
  square.add_face(a, c, e);
  const auto binary = std::filesystem::temp_directory_path() / "relrad_test_binary.off";
  ASSERT_TRUE(OpenMesh::IO::write_mesh(square, binary.string(), OpenMesh::IO::Options::Binary));
  const auto coloured = write_temp("c.off", "COFF\n4 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n"
                                            "1 1 0 0 0 255\n0 1 0 9 9 9\n4 0 1 2 3 10 20 30\n");
  Diagnostics d;
  const auto from_binary = read_mesh_file(binary, "binary.off", d);
  const auto from_coloured = read_mesh_file(coloured, "c.off", d);
  EXPECT_FALSE(d.has_errors()) << d.all().front().message;
  ASSERT_EQ(from_binary.size(), 1u);
  ASSERT_EQ(from_coloured.size(), 1u);
  EXPECT_EQ(from_binary[0].mesh.n_faces(), 2u);
  EXPECT_EQ(from_coloured[0].mesh.n_faces(), 2u);
}

TEST(MeshReader, RefusesOffCornerCountsTheFileCannotHold) {
  // OpenMesh 9 reserves one handle per announced corner: "-1" and overlong numbers become
  // 2^32 - 1 as unsigned, 16 GiB (fuzz_mesh ran out of memory on such a file).
  auto u32 = [](std::uint32_t v) {
    return std::string{char(v & 255), char(v >> 8 & 255), char(v >> 16 & 255), char(v >> 24)};
  };
  std::string binary = "OFF BINARY\n" + u32(3) + u32(1) + u32(0);
  for (int k = 0; k < 9; ++k) binary += u32(k == 3 || k == 7 ? 0x3f800000u : 0u);
  binary += u32(0xffffffffu) + u32(0) + u32(1) + u32(2);
  const auto bin = write_temp("huge.off", binary);
  const auto text = write_temp("neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 1 2\n");
  Diagnostics d;
  EXPECT_TRUE(read_mesh_file(bin, "huge.off", d).empty());
  EXPECT_TRUE(read_mesh_file(text, "neg.off", d).empty());
  ASSERT_EQ(d.all().size(), 2u);
  EXPECT_EQ(d.all()[0].message,
            "OFF face 0 (byte 59): corner count 4294967295, more than the rest of the file can hold");
  EXPECT_EQ(d.all()[1].place, "6");
  EXPECT_EQ(d.all()[1].message, "OFF face 0: corner count \"-1\" is not a whole number the file can hold");
}

TEST(MeshReader, ReadsOffNumbersTheWayOpenMeshDoes) {
  // OpenMesh reads OFF with >> into unsigned and float, not token by token: in "2-5" the second
  // face's corner count is "-5", i.e. 2^32 - 5, and after a failed read it goes on with the
  // stream failed and the last count for every face. fuzz_mesh ran it out of memory on such a
  // file (tests/fuzz/corpus/mesh/regression-off-typed-read-oom), which a token walk passed.
  const std::string vertices = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n";
  const auto dash = write_temp("dash.off", vertices + "3 0 1 2-5 0 1\n");
  const auto word = write_temp("word.off", vertices + "3 0 1 x\n3 0 1 2\n");
  const auto nan = write_temp("nan.off", "OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n");
  const auto glued = write_temp("glued.off", vertices + "3 0 1 2\n3 0 1 2\n");
  Diagnostics d;
  EXPECT_TRUE(read_mesh_file(dash, "dash.off", d).empty());
  EXPECT_TRUE(read_mesh_file(word, "word.off", d).empty());
  EXPECT_TRUE(read_mesh_file(nan, "nan.off", d).empty());
  ASSERT_EQ(d.all().size(), 3u);
  EXPECT_EQ(d.all()[0].place, "6");
  EXPECT_EQ(d.all()[0].message,
            "OFF face 1: corner count \"-5\" is not a whole number the file can hold");
  EXPECT_EQ(d.all()[1].place, "6");
  EXPECT_EQ(d.all()[1].message, "OFF face 0: corner indices must be whole numbers");
  EXPECT_EQ(d.all()[2].place, "4");
  EXPECT_EQ(d.all()[2].message, "OFF vertex 1: expected 3 numbers, got \"1 0 nan\"");
  Diagnostics fine;
  ASSERT_EQ(read_mesh_file(glued, "glued.off", fine).size(), 1u);
  EXPECT_FALSE(fine.has_errors());
}

TEST(MeshReader, ChecksPlyHeadersWhateverTheCaseOfTheMagic) {
  // OpenMesh 9 takes "PLY" as the magic too, and looped on a damaged header after it
  // (fuzz_mesh, timeouts); a good upper-case header still reads.
  const std::string body = "format ascii 1.0\nelement vertex 3\nproperty float x\n"
                           "property float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n"
                           "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto good = write_temp("upper.ply", "PLY\n" + body);
  const auto bad = write_temp("upper_bad.ply", "PLY\nelement ' \xb0\n" + body);
  // OpenMesh trims the magic line: " ply" counts too, and so does "ply" after more blanks than
  // the check once looked at (86 vertical tabs: a fuzz_mesh timeout).
  const auto spaced = write_temp("spaced.ply", " ply \nformat ascii 1.0\nelement vertex5");
  const auto blanks = write_temp("blanks.ply", std::string(86, '\v') + "ply\n" +
                                                   "format ascii 1.0\nelement vertex5");
  Diagnostics d;
  EXPECT_EQ(read_mesh_file(good, "upper.ply", d).size(), 1u);
  EXPECT_FALSE(d.has_errors());
  EXPECT_TRUE(read_mesh_file(bad, "upper_bad.ply", d).empty());
  EXPECT_TRUE(read_mesh_file(spaced, "spaced.ply", d).empty());
  EXPECT_TRUE(read_mesh_file(blanks, "blanks.ply", d).empty());
  ASSERT_EQ(d.error_count(), 3);
  EXPECT_EQ(d.all()[0].place, "2");
  EXPECT_EQ(d.all()[1].place, "3");
  EXPECT_EQ(d.all()[2].place, "3");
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
