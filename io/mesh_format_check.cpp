#include "io/mesh_format_check.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <set>
#include <sstream>
#include <vector>

namespace relrad {

namespace {

bool is_count(const std::string& text) {
  return !text.empty() && text.size() <= 18 &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// A scalar type name of the PLY format.
bool ply_type(const std::string& name) {
  static const std::set<std::string> types = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return types.count(name) > 0;
}

}  // namespace

// OpenMesh 9's PLY header parser loops forever (printing "Unsupported keyword" without end,
// found by fuzz_mesh) when a number in the header does not parse or the header has no
// end_header; so a file that says it is PLY gets its header checked here first.
bool check_ply_header(const std::string& bytes, const std::string& display_name,
                      Diagnostics& diagnostics) {
  std::istringstream in(bytes);
  std::string line;
  auto fail = [&](int number, const std::string& message) {
    diagnostics.error(display_name, number > 0 ? std::to_string(number) : "",
                      "PLY header: " + message);
    return false;
  };
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string x; fields >> x;) f.push_back(x);
    if (f.empty()) return fail(number, "empty line");
    const std::string& key = f[0];
    if (number == 1) {
      if ((key != "ply" && key != "PLY") || f.size() != 1)
        return fail(number, "the first line must be \"ply\"");
    } else if (key == "end_header") {
      return true;
    } else if (key == "format") {
      const bool known = f.size() == 3 && (f[1] == "ascii" || f[1] == "binary_little_endian" ||
                                           f[1] == "binary_big_endian");
      if (!known || f[2] != "1.0")
        return fail(number, "must be \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
    } else if (key == "element") {
      if (f.size() != 3 || !is_count(f[2]))
        return fail(number, "must be \"element NAME COUNT\" with COUNT a whole number, got \"" +
                                line + "\"");
    } else if (key == "property") {
      // "property list uchar" (no second type, no name) also made OpenMesh loop (fuzz_mesh).
      const bool list = f.size() == 5 && f[1] == "list" && ply_type(f[2]) && ply_type(f[3]);
      if (!(f.size() == 3 && ply_type(f[1])) && !list)
        return fail(number,
                    "must be \"property TYPE NAME\" or \"property list TYPE TYPE NAME\" "
                    "with PLY types (char, uchar, short, ushort, int, uint, float, "
                    "double, int8 ... float64)");
    } else if (key != "comment" && key != "obj_info") {
      return fail(number, "unknown keyword \"" + key.substr(0, 40) + "\"");
    }
  }
  return fail(0, "no end_header line");
}

namespace {

/// What an OFF keyword ([ST][C][N]OFF) adds to each vertex and face, as OpenMesh 9 reads them.
struct OffLayout {
  bool texcoords = false, colours = false, normals = false, binary = false;
  /// Bytes per vertex in BINARY: xyz floats, normal floats, colour as 3 ints, uv floats.
  std::size_t vertex_bytes() const {
    return 12 + (normals ? 12 : 0) + (colours ? 12 : 0) + (texcoords ? 8 : 0);
  }
};

std::string line_of(const std::string& bytes, std::size_t offset) {
  return std::to_string(
      1 + std::count(bytes.begin(), bytes.begin() + std::min(offset, bytes.size()), '\n'));
}

std::string promises_too_much(std::uint64_t vertices, std::uint64_t faces, std::size_t bytes) {
  return "OFF header: it promises " + std::to_string(vertices) + " vertices and " +
         std::to_string(faces) + " faces, more than its " + std::to_string(bytes) +
         " bytes can hold";
}

/// The text from `from` (whitespace skipped) to `to` or the end of its line, at most 40
/// characters, to quote in messages.
std::string excerpt(const std::string& bytes, std::size_t from, std::size_t to) {
  from = std::min(bytes.find_first_not_of(" \t\r\n\v\f", from), bytes.size());
  to = std::min({to, bytes.find_first_of("\r\n", from), bytes.size()});
  return bytes.substr(from, std::min<std::size_t>(to > from ? to - from : 0, 40));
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
  // tellg is -1 (SIZE_MAX here) at the end of the file, where a read that follows fails anyway.
  auto offset = [&in] {
    return static_cast<std::size_t>(static_cast<std::streamoff>(in.tellg()));
  };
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
    if (!(in >> corners)) {
      return fail("face", f,
                  "no corner count, got \"" + excerpt(bytes, at, std::string::npos) + "\"");
    }
    if (corners > limit) {
      return fail("face", f, "corner count \"" + excerpt(bytes, at, offset()) +
                                 "\" is not a whole number the file can hold");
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
