#include "io/formats/mesh/mesh_format_check.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>

#include "io/formats/mesh/mesh_format_check_detail.hpp"

namespace relrad {

namespace {

using detail::excerpt;
using detail::is_count;
using detail::line_of;
using detail::stream_offset;
using detail::word_at;

/// What an OFF keyword ([ST][C][N]OFF) adds to each vertex and face, as OpenMesh 9 reads them.
struct OffLayout {
  bool texcoords = false, colours = false, normals = false, binary = false;
  /// Bytes per vertex in BINARY: xyz floats, normal floats, colour as 3 ints, uv floats.
  std::size_t vertex_bytes() const {
    return 12 + (normals ? 12 : 0) + (colours ? 12 : 0) + (texcoords ? 8 : 0);
  }
};

std::string promises_too_much(std::uint64_t vertices, std::uint64_t faces, std::size_t bytes) {
  return "OFF header: it promises " + std::to_string(vertices) + " vertices and " +
         std::to_string(faces) + " faces, more than its " + std::to_string(bytes) +
         " bytes can hold";
}

// The body is read with the typed extractions OpenMesh 9's read_ascii uses (float coordinates,
// unsigned counts and indices), so both see the same numbers: "-31770" is a corner count of
// 2^32 - 31770 to it and "1-3" two numbers. A corner count above half the file's size cannot be
// honest (every index takes a digit and a separator) and makes OpenMesh push that many handles
// (2^32 - 1: 16 GiB). A failed extraction is refused too: OpenMesh goes on after one with the
// stream failed and the last count it read for every later face (fuzz_mesh: out of memory).
bool check_text_body(std::istringstream& in, const std::string& bytes, std::uint64_t vertices,
                     std::uint64_t faces, const OffLayout& layout, const std::string& name,
                     Diagnostics& diagnostics) {
  std::size_t at = 0;
  auto fail = [&](const std::string& what, std::uint64_t number, const std::string& problem) {
    diagnostics.error(name, line_of(bytes, at),
                      "OFF " + what + " " + std::to_string(number) + ": " + problem);
    return false;
  };
  // At the end of the file the offset is SIZE_MAX, where a read that follows fails anyway.
  auto offset = [&in] { return stream_offset(in); };
  auto mark = [&] { at = offset(); };
  std::string rest;
  float coordinate = 0;
  for (std::uint64_t v = 0; v < vertices; ++v) {
    mark();
    for (int k = 0; k < (layout.normals ? 6 : 3); ++k) in >> coordinate;
    if (!in) {
      return fail("vertex", v, std::string("expected ") + (layout.normals ? "6" : "3") +
                                   " numbers, got \"" + excerpt(bytes, at, std::string::npos) +
                                   "\"");
    }
    std::getline(in, rest);  // colours and texture coordinates, read from the line by OpenMesh
  }
  const double limit = static_cast<double>(bytes.size()) / 2.0;
  unsigned corners = 0, index = 0;
  for (std::uint64_t f = 0; f < faces; ++f) {
    mark();
    if (!(in >> corners) || corners > limit) {
      const std::string count = in ? excerpt(bytes, at, offset()) : word_at(bytes, at);
      return fail("face", f,
                  "corner count \"" + count + "\" is not a whole number the file can hold");
    }
    for (unsigned k = 0; k < corners && in >> index; ++k) {
    }
    if (!in) return fail("face", f, "corner indices must be whole numbers");
    if (layout.colours) std::getline(in, rest);
  }
  return true;
}

bool check_text_faces(const std::string& bytes, const OffLayout& layout, const std::string& name,
                      Diagnostics& diagnostics) {
  std::istringstream in(bytes);
  std::string line;
  std::getline(in, line);
  std::string counts[3];
  in >> counts[0] >> counts[1] >> counts[2];
  if (!is_count(counts[0]) || !is_count(counts[1]) || !is_count(counts[2])) {
    diagnostics.error(name, "2",
                      "OFF header: the keyword line must be followed by three whole "
                      "numbers: vertices, faces, edges");
    return false;
  }
  const auto vertices = std::stoull(counts[0]), faces = std::stoull(counts[1]);
  if (vertices * 6.0 + faces * 8.0 > static_cast<double>(bytes.size())) {
    diagnostics.error(name, "", promises_too_much(vertices, faces, bytes.size()));
    return false;
  }
  return check_text_body(in, bytes, vertices, faces, layout, name, diagnostics);
}

bool check_binary_faces(const std::string& bytes, std::size_t pos, const OffLayout& layout,
                        const std::string& name, Diagnostics& diagnostics) {
  auto read_u32 = [&](std::uint64_t& value) {  // little-endian, as OpenMesh reads BINARY OFF
    if (pos + 4 > bytes.size()) return false;
    value = 0;
    for (int k = 3; k >= 0; --k) value = value << 8 | static_cast<unsigned char>(bytes[pos + k]);
    pos += 4;
    return true;
  };
  std::uint64_t vertices = 0, faces = 0, edges = 0;
  if (!read_u32(vertices) || !read_u32(faces) || !read_u32(edges)) {
    diagnostics.error(name, "",
                      "OFF header: BINARY data ends before the vertex, face and edge counts");
    return false;
  }
  if (vertices * layout.vertex_bytes() + faces * 16 > bytes.size() - pos) {
    diagnostics.error(name, "", promises_too_much(vertices, faces, bytes.size()));
    return false;
  }
  pos += vertices * layout.vertex_bytes();
  std::uint64_t corners = 0;
  for (std::uint64_t f = 0; f < faces && read_u32(corners); ++f) {
    if (corners > (bytes.size() - pos) / 4) {
      diagnostics.error(name, "",
                        "OFF face " + std::to_string(f) + " (byte " + std::to_string(pos - 4) +
                            "): corner count " + std::to_string(corners) +
                            ", more than the rest of the file can hold");
      return false;
    }
    pos += corners * 4;
  }
  return true;
}

}  // namespace

// OpenMesh 9's OFF reader spins for minutes on counts that do not parse or promise far more
// than the file holds (fuzz_mesh: 15 bytes, "OFF\0# light0 72") and allocates without bound on a
// huge corner count (fuzz_mesh: "2555...5 1 0" as a face line), so the file is walked the way
// OpenMesh reads it first: keyword line, counts, vertices (each taking at least 6 bytes in text,
// 12 in binary), then each face's corner count.
bool check_off_file(const std::string& bytes, const std::string& display_name,
                    Diagnostics& diagnostics) {
  const std::size_t end_of_line = bytes.find('\n');
  const std::string first = bytes.substr(0, end_of_line);
  auto has = [&first](std::size_t at, const std::string& word) {
    return at <= first.size() && first.compare(at, word.size(), word) == 0;
  };
  OffLayout layout;
  std::size_t p = 0;
  if (has(p, "ST")) layout.texcoords = true, p += 2;
  if (has(p, "C")) layout.colours = true, ++p;
  if (has(p, "N")) layout.normals = true, ++p;
  if (!has(p, "OFF")) {
    diagnostics.error(display_name, "1",
                      "OFF header: the file must start with \"OFF\" (or COFF, "
                      "NOFF, CNOFF, STOFF, with \" BINARY\" for binary data)");
    return false;
  }
  layout.binary = has(p + 4, "BINARY");
  if (!layout.binary && bytes.find('\0') != std::string::npos) {
    diagnostics.error(display_name, "", "OFF header: binary data in a text OFF file");
    return false;
  }
  if (layout.binary)
    return check_binary_faces(bytes,
                              end_of_line == std::string::npos ? bytes.size() : end_of_line + 1,
                              layout, display_name, diagnostics);
  return check_text_faces(bytes, layout, display_name, diagnostics);
}

}  // namespace relrad
