// The PLY pre-check (io/formats/mesh/ply_check.cpp) through read_mesh_file: what OpenMesh 9 writes and reads
// passes; what would make it allocate without bound, loop, or misread is refused with its place.
#include <gtest/gtest.h>

// gcc 12 warns inside OpenMesh's colour property templates (a false -Wmaybe-uninitialized in
// PropertyT<Vec3uc>::push_back) once a test requests vertex colours.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "io/formats/mesh/mesh_reader.hpp"

namespace relrad {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& bytes) {
  const auto path = std::filesystem::temp_directory_path() / ("relrad_ply_" + name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const std::string xyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
const std::string ascii = "ply\nformat ascii 1.0\n";
const std::string triangle = "0 0 0\n1 0 0\n0 1 0\n";

/// "place: message" of the first error reading `bytes` as a .ply file gives; "" when it reads.
std::string error_of(const std::string& name, const std::string& bytes) {
  Diagnostics d;
  const auto parts = read_mesh_file(write_temp(name, bytes), name, d);
  for (const auto& m : d.all())
    if (m.severity == Diagnostic::Severity::Error)
      return (m.place.empty() ? "" : m.place + ": ") + m.message;
  return parts.size() == 1 ? "" : "no part";
}

TEST(PlyCheck, ReadsWhatOpenMeshWritesInEveryEncoding) {
  // Binary data starts 12 bytes after where OpenMesh looked for end_header: the check must agree
  // with it on OpenMesh's own files, little- and big-endian, with vertex and face colours.
  TriMesh square;
  square.request_vertex_colors();
  square.request_face_colors();
  const auto a = square.add_vertex({0, 0, 0}), b = square.add_vertex({1, 0, 0});
  const auto c = square.add_vertex({1, 1, 0}), e = square.add_vertex({0, 1, 0});
  square.add_face(a, b, c);
  square.add_face(a, c, e);
  using Options = OpenMesh::IO::Options;
  const Options colours = Options(Options::VertexColor) + Options::FaceColor;
  const std::vector<std::pair<std::string, Options>> encodings = {
      {"ascii.ply", colours},
      {"little.ply", colours + Options::Binary + Options::LSB},
      {"big.ply", colours + Options::Binary + Options::MSB}};
  for (const auto& [name, options] : encodings) {
    SCOPED_TRACE(name);
    const auto path = std::filesystem::temp_directory_path() / ("relrad_ply_" + name);
    ASSERT_TRUE(OpenMesh::IO::write_mesh(square, path.string(), options));
    Diagnostics d;
    const auto parts = read_mesh_file(path, name, d);
    EXPECT_FALSE(d.has_errors()) << (d.all().empty() ? "" : d.all()[0].message);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].mesh.n_faces(), 2u);
  }
}

TEST(PlyCheck, ReadsCommentsCustomPropertiesQuadsAndTrailingElements) {
  const std::string file = ascii + "comment made by hand\nobj_info a test\n" + xyz +
                           "property uchar quality\nelement face 1\n"
                           "property list uchar int vertex_index\nproperty float weight\n"
                           "element edge 1\nproperty int vertex1\nend_header\n"
                           "0 0 0 7\n1 0 0 7\n0 1 0 7\n3 0 1 2 0.5\n0\n";
  EXPECT_EQ(error_of("custom.ply", file), "");
}

TEST(PlyCheck, RefusesCountsOpenMeshWouldAllocateFor) {
  // OpenMesh reads an ascii corner count as unsigned whatever the declared type: "-1" is
  // 2^32 - 1 corners, 16 GiB of handles (out of memory, found by review after fuzz_mesh's OFF
  // finding). It reserves for the declared vertex count before reading a byte.
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  EXPECT_EQ(error_of("negative.ply", ascii + xyz + face + triangle + "-1 0 1 2\n"),
            "13: PLY face 0, property \"vertex_indices\": corner count \"-1\" is not a whole "
            "number the file can hold");
  std::string huge = ascii + xyz + face + triangle;
  huge.replace(huge.find("vertex 3"), 8, "vertex 4000000000");
  EXPECT_EQ(error_of("huge.ply", huge),
            "PLY header: its element counts need at least 24000000002 bytes of data, more than "
            "the file's " + std::to_string(huge.size()));
  std::string overlong = huge;
  overlong.replace(overlong.find("4000000000"), 10, "99999999999");
  EXPECT_EQ(error_of("overlong.ply", overlong), "3: PLY header: element count above 4294967295");
  // Binary: an "int" count of -1, read into OpenMesh's unsigned count.
  std::string binary = "ply\nformat binary_little_endian 1.0\n" + xyz +
                       "element face 1\nproperty list int int vertex_indices\nend_header\n";
  binary += std::string(36, '\0') + std::string(4, '\xff') + std::string(12, '\0');
  EXPECT_EQ(error_of("negative_binary.ply", binary),
            "byte 203: PLY face 0, property \"vertex_indices\": corner count 4294967295, more "
            "than the rest of the file can hold");
}

TEST(PlyCheck, RefusesWhatOpenMeshWouldMisread) {
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  // A list OpenMesh skips one word of: every later value would be shifted.
  std::string list = ascii + xyz + "property list uchar float extra\n" + face;
  EXPECT_EQ(error_of("list.ply", list + "0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
            "7: PLY header: list property \"extra\" of element \"vertex\": OpenMesh 9 reads no "
            "list but the face's vertex_indices");
  // "0.5x" would be read as 0.5, then "x" as the next value.
  EXPECT_EQ(error_of("partial.ply", ascii + xyz + face + "0 0 0\n1 0.5x 0\n0 1 0\n3 0 1 2\n"),
            "11: PLY vertex 1, property \"y\": expected a number, got \"0.5x 0\"");
  // Binary int coordinates: OpenMesh converts none and reads no bytes for them.
  std::string int_x = "ply\nformat binary_little_endian 1.0\n" + xyz + face;
  int_x.replace(int_x.find("float x"), 7, "int x");
  EXPECT_EQ(error_of("int_x.ply", int_x + std::string(49, '\0')),
            "4: PLY header: vertex property \"x\" must be float or double in a binary file "
            "(OpenMesh 9 reads no other type for it)");
  // A comment just before end_header: OpenMesh would start the data one byte late.
  std::string comment = "ply\nformat binary_little_endian 1.0\n" + xyz + face;
  comment.insert(comment.find("end_header"), "comment late\n");
  EXPECT_EQ(error_of("comment.ply", comment + std::string(49, '\0')),
            "10: PLY header: in binary files end_header must be alone on its line, right after "
            "the previous line, each ending in one newline (OpenMesh 9 counts on it)");
  EXPECT_EQ(error_of("two_faces.ply", ascii + xyz + "element face 1\n" + face + triangle),
            "8: PLY header: a second \"face\" element (OpenMesh 9 would mix their counts)");
  // Without a format line OpenMesh reads end_header as the format keyword, and the header never
  // ends for a word-by-word reader.
  EXPECT_EQ(error_of("no_format.ply", "ply\nend_header\n"),
            "2: PLY header: the second line must be \"format ascii|binary_little_endian|"
            "binary_big_endian 1.0\"");
  // OpenMesh reserves for the vertex count wherever it is declared, but reads nothing after the
  // faces.
  EXPECT_EQ(error_of("late.ply", ascii + "element face 1\n"
                                 "property list uchar int vertex_indices\n" + xyz +
                                 "end_header\n3 0 1 2\n" + triangle),
            "5: PLY header: the vertex element after the face element (OpenMesh 9 stops reading "
            "at the faces)");
  EXPECT_EQ(error_of("early.ply", ascii + "property float x\n" + xyz + face + triangle),
            "3: PLY header: a property before any element");
  EXPECT_EQ(error_of("no_z.ply", ascii + "element vertex 1\nproperty float x\nproperty float y\n" +
                                     face + "0 0\n"),
            "3: PLY header: the vertex element needs the properties x, y and z, once each");
}

}  // namespace
}  // namespace relrad
