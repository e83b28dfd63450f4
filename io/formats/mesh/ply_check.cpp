// The PLY pre-check: the header line by line, then the file read the way OpenMesh 9.0's
// PLYReader.cc reads it (token by token in the header, the same typed extractions or byte counts
// in the body), so that what OpenMesh would loop on, allocate without bound for or misread is
// refused first, with the line or byte named.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <vector>

#include "io/formats/mesh/mesh_format_check.hpp"
#include "io/formats/mesh/mesh_format_check_detail.hpp"

namespace relrad {

namespace {

using detail::excerpt;
using detail::is_count;
using detail::line_of;
using detail::skip_space;
using detail::stream_offset;
using detail::word_at;

/// A scalar type name of the PLY format.
bool ply_type(const std::string& name) {
  static const std::set<std::string> types = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return types.count(name) > 0;
}

// OpenMesh 9's PLY header parser loops forever (printing "Unsupported keyword" without end,
// found by fuzz_mesh) when a number in the header does not parse or the header has no
// end_header; so every header line is checked first.
bool check_header_lines(const std::string& bytes, const std::string& display_name,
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

/// A PLY scalar type: bytes in binary data, signed, floating point.
struct PlyType {
  int size = 0;
  bool is_signed = false, is_float = false;
};

// OpenMesh's get_property_type: the first of these names that either word equals.
PlyType type_of(const std::string& a, const std::string& b) {
  static const std::array<std::pair<const char*, PlyType>, 16> order = {{
      {"float32", {4, true, true}}, {"float64", {8, true, true}}, {"float", {4, true, true}},
      {"double", {8, true, true}},  {"int8", {1, true, false}},   {"uint8", {1, false, false}},
      {"char", {1, true, false}},   {"uchar", {1, false, false}}, {"int32", {4, true, false}},
      {"uint32", {4, false, false}}, {"int", {4, true, false}},   {"uint", {4, false, false}},
      {"int16", {2, true, false}},  {"uint16", {2, false, false}}, {"short", {2, true, false}},
      {"ushort", {2, false, false}}}};
  for (const auto& [name, type] : order)
    if (a == name || b == name) return type;
  return {};
}

/// How OpenMesh reads one property of an element: into a float (coordinates, normals, texture
/// coordinates, float colours), an int (other colours), a skipped word (everything else), or a
/// face's vertex index list (an unsigned count, then that many unsigned indices).
enum class Read { Float, Int, Token, Indices };

struct PlyProperty {
  std::string name;
  Read read = Read::Token;
  PlyType type;        // of the value; of each index for Indices
  PlyType count_type;  // Indices only
};

struct PlyElement {
  enum Kind { Vertex, Face, Other } kind = Other;
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;  // of its "element" line, 1-based
  std::vector<PlyProperty> properties;
};

struct PlyLayout {
  bool binary = false, big_endian = false;
  std::vector<PlyElement> elements;  // OpenMesh reads them up to and with the first face element
  std::size_t body = 0;              // where OpenMesh starts reading the data
};

class PlyChecker {
 public:
  PlyChecker(const std::string& bytes, const std::string& name, Diagnostics& diagnostics)
      : m_bytes(bytes), m_name(name), m_diagnostics(diagnostics) {}

  bool run() {
    return check_header_lines(m_bytes, m_name, m_diagnostics) && parse_header() &&
           check_sizes() && (m_layout.binary ? walk_binary() : walk_ascii());
  }

 private:
  bool fail(const std::string& place, const std::string& message) {
    m_diagnostics.error(m_name, place, "PLY " + message);
    return false;
  }
  bool parse_header();
  bool add_property(std::istringstream& in, std::size_t line);
  bool check_sizes();
  bool walk_ascii();
  bool walk_binary();
  std::string item(const PlyElement& e, std::uint64_t i, const PlyProperty& p) const {
    return e.name + " " + std::to_string(i) + ", property \"" + p.name + "\"";
  }

  const std::string& m_bytes;
  const std::string& m_name;
  Diagnostics& m_diagnostics;
  PlyLayout m_layout;
};

// As can_u_read does: the header is read word by word with >> (so an obj_info line's words are
// keywords too), a comment line skipped with getline. In binary files OpenMesh then seeks to 12
// bytes (14 after "\r\n") past where "end_header" was looked for; this must be the byte after
// the end_header line, or it would read the data from the wrong place.
bool PlyChecker::parse_header() {
  std::istringstream in(m_bytes);
  std::string word, format, version;
  std::getline(in, word);
  in >> word >> format >> version;
  if (word != "format" ||
      (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian"))
    return fail("2", "header: the second line must be \"format ascii|binary_little_endian|"
                     "binary_big_endian 1.0\"");
  m_layout.binary = format != "ascii";
  m_layout.big_endian = format == "binary_big_endian";
  bool vertex_seen = false, face_seen = false;
  std::size_t line = 1, counted = 0;
  for (;;) {
    const std::size_t before = stream_offset(in);
    // Counted on from the last word (not from the start each time: headers can be long).
    const std::size_t next_word = skip_space(m_bytes, before);
    line += std::count(m_bytes.begin() + counted, m_bytes.begin() + next_word, '\n');
    counted = next_word;
    if (!(in >> word)) return fail("", "header: no end_header (its line was read as part of "
                                       "another one)");
    if (word == "end_header") {
      if (!m_layout.binary) {
        m_layout.body = stream_offset(in);
        return true;
      }
      m_layout.body = before + (m_bytes.compare(before, 2, "\r\n") == 0 ? 14 : 12);
      const std::size_t after = m_bytes.find("end_header", before) + 10;
      const std::size_t data = m_bytes.compare(after, 1, "\n") == 0      ? after + 1
                               : m_bytes.compare(after, 2, "\r\n") == 0 ? after + 2
                                                                       : std::string::npos;
      if (m_layout.body != data)
        return fail(std::to_string(line),
                    "header: in binary files end_header must be alone on its line, right after "
                    "the previous line, each ending in one newline (OpenMesh 9 counts on it)");
      return true;
    }
    if (word == "comment") {
      std::getline(in, word);
    } else if (word == "element") {
      PlyElement e;
      unsigned count = 0;  // OpenMesh's type: a larger count fails to read, and it loops
      if (!(in >> e.name >> count))
        return fail(std::to_string(line), "header: element count above 4294967295");
      e.count = count;
      e.line = line;
      e.kind = e.name == "vertex" ? PlyElement::Vertex
               : e.name == "face" ? PlyElement::Face
                                  : PlyElement::Other;
      bool& seen = e.kind == PlyElement::Vertex ? vertex_seen : face_seen;
      if (e.kind != PlyElement::Other && seen)
        return fail(std::to_string(line), "header: a second \"" + e.name +
                                              "\" element (OpenMesh 9 would mix their counts)");
      if (e.kind == PlyElement::Vertex && face_seen)
        return fail(std::to_string(line), "header: the vertex element after the face element "
                                          "(OpenMesh 9 stops reading at the faces)");
      if (e.kind != PlyElement::Other) seen = true;
      m_layout.elements.push_back(e);
    } else if (word == "property") {
      if (!add_property(in, line)) return false;
    }
  }
}

// Classifies a property as PLYReader does by the name within its element. Refused: what
// OpenMesh 9 would misread, i.e. lists other than the face's vertex_indices (it skips one word
// or one value of them) and, in binary files, types it cannot convert (it then reads no bytes).
bool PlyChecker::add_property(std::istringstream& in, std::size_t line) {
  const std::string place = std::to_string(line);
  if (m_layout.elements.empty()) return fail(place, "header: a property before any element");
  PlyElement& e = m_layout.elements.back();
  std::string first, second;
  in >> first;
  PlyProperty p;
  if (first == "list") {
    in >> first >> second >> p.name;
    static const std::set<std::string> counts = {"uint8", "uint16", "uchar", "int"};
    if (e.kind != PlyElement::Face || (p.name != "vertex_indices" && p.name != "vertex_index"))
      return fail(place, "header: list property \"" + p.name + "\" of element \"" + e.name +
                             "\": OpenMesh 9 reads no list but the face's vertex_indices");
    if (!counts.count(first))
      return fail(place, "header: the vertex_indices count type must be uchar, uint8, uint16 "
                         "or int (what OpenMesh 9 reads), not " + first);
    p.read = Read::Indices;
    p.count_type = type_of(first, first);
    p.type = type_of(second, second);
    if (m_layout.binary && p.type.is_float)
      return fail(place, "header: vertex_indices of type " + second + " in a binary file");
    e.properties.clear();  // as OpenMesh does with face properties declared before the indices
    e.properties.push_back(p);
    return true;
  }
  in >> second;
  p.type = type_of(first, second);
  p.name = ply_type(first) ? second : first;
  static const std::set<std::string> vertex_floats = {"x", "y", "z", "nx", "ny", "nz",
                                                      "u", "s", "v", "t"};
  static const std::set<std::string> colours = {"red", "green", "blue", "alpha"};
  const bool colour = colours.count(p.name) ||
                      (e.kind == PlyElement::Vertex && p.name.rfind("diffuse_", 0) == 0 &&
                       colours.count(p.name.substr(8)) && p.name != "diffuse_alpha");
  if (e.kind == PlyElement::Vertex && vertex_floats.count(p.name)) {
    p.read = Read::Float;
    if (m_layout.binary && !p.type.is_float)
      return fail(place, "header: vertex property \"" + p.name +
                             "\" must be float or double in a binary file (OpenMesh 9 reads "
                             "no other type for it)");
  } else if (e.kind != PlyElement::Other && colour) {
    p.read = p.type.is_float && p.type.size == 4 ? Read::Float : Read::Int;
    if (m_layout.binary && p.type.is_float && p.type.size == 8)
      return fail(place, "header: colour \"" + p.name + "\" of type double in a binary file");
  }
  e.properties.push_back(p);
  return true;
}

// OpenMesh reserves room for the vertex and face counts before reading anything, and loops over
// every element's count: each must be one the file's bytes can hold (in text at least a digit
// and a separator per value, in binary the values' sizes).
bool PlyChecker::check_sizes() {
  std::uint64_t bytes_needed = 0;
  for (const PlyElement& e : m_layout.elements) {
    if (e.kind == PlyElement::Vertex) {
      int x = 0, y = 0, z = 0;
      for (const PlyProperty& p : e.properties) {
        if (p.read != Read::Float) continue;
        x += p.name == "x", y += p.name == "y", z += p.name == "z";
      }
      if (x != 1 || y != 1 || z != 1)
        return fail(std::to_string(e.line), "header: the vertex element needs the properties "
                                            "x, y and z, once each");
    }
    if (e.count > 0 && e.properties.empty())
      return fail(std::to_string(e.line), "header: element \"" + e.name + "\" has no properties");
    std::uint64_t per_item = 0;
    for (const PlyProperty& p : e.properties)
      per_item += m_layout.binary ? (p.read == Read::Indices ? p.count_type.size : p.type.size) : 2;
    bytes_needed += e.count * per_item;
    if (e.kind == PlyElement::Face) break;
  }
  if (bytes_needed > m_bytes.size() - std::min(m_layout.body, m_bytes.size()))
    return fail("", "header: its element counts need at least " + std::to_string(bytes_needed) +
                        " bytes of data, more than the file's " + std::to_string(m_bytes.size()));
  return true;
}

// The data as read_ascii reads it, extraction by extraction. Each must succeed and take a whole
// word: after a failed one OpenMesh goes on with the stream failed and an uninitialised or stale
// corner count for every face (out of memory), and a partial one shifts every later value.
bool PlyChecker::walk_ascii() {
  std::istringstream in(m_bytes);
  in.seekg(static_cast<std::streamoff>(m_layout.body));
  const double limit = static_cast<double>(m_bytes.size()) / 2.0;
  std::size_t at = 0;
  // SIZE_MAX once the stream has failed: quotes then run to the line's end.
  auto offset = [&in] { return stream_offset(in); };
  auto whole = [&in] {
    const int next = in.peek();
    return next == std::char_traits<char>::eof() || std::isspace(next);
  };
  auto read = [&](Read kind) {
    at = offset();
    float f = 0;
    int i = 0;
    std::string word;
    if (kind == Read::Float) in >> f;
    else if (kind == Read::Int) in >> i;
    else in >> word;
    return !in.fail() && whole();
  };
  for (const PlyElement& e : m_layout.elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        const char* what = p.read == Read::Float ? "a number" : "a whole number";
        if (p.read != Read::Indices) {
          if (!read(p.read))
            return fail(line_of(m_bytes, at), item(e, i, p) + ": expected " + what + ", got \"" +
                                                  excerpt(m_bytes, at, std::string::npos) + "\"");
          continue;
        }
        at = offset();
        unsigned corners = 0, index = 0;  // OpenMesh's type: "-1" is 4294967295 to it
        if (!(in >> corners) || !whole() || corners > limit) {
          const std::string count = in ? excerpt(m_bytes, at, offset()) : word_at(m_bytes, at);
          return fail(line_of(m_bytes, at), item(e, i, p) + ": corner count \"" + count +
                                                "\" is not a whole number the file can hold");
        }
        for (unsigned k = 0; k < corners; ++k) {
          if (!(in >> index) || !whole())
            return fail(line_of(m_bytes, at), item(e, i, p) + ": vertex indices must be whole "
                                                              "numbers");
        }
      }
    }
    if (e.kind == PlyElement::Face) break;
  }
  return true;
}

// The data as read_binary reads it: each value's size, and each face's corner count (in the
// file's byte order; a signed "int" count of -1 is 4294967295 to OpenMesh) within the bytes left.
bool PlyChecker::walk_binary() {
  std::size_t pos = m_layout.body;
  auto count_at = [&](const PlyType& type) {
    std::uint64_t value = 0;
    for (int k = 0; k < type.size; ++k) {
      const int byte = m_layout.big_endian ? k : type.size - 1 - k;
      value = value << 8 | static_cast<unsigned char>(m_bytes[pos + byte]);
    }
    return value;  // a signed count's bytes as unsigned, as OpenMesh assigns it
  };
  auto byte = [](std::size_t at) { return "byte " + std::to_string(at); };
  for (const PlyElement& e : m_layout.elements) {
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.properties) {
        const std::size_t start = pos;
        const int size = p.read == Read::Indices ? p.count_type.size : p.type.size;
        if (pos + size > m_bytes.size())
          return fail(byte(start), item(e, i, p) + ": the data ends here");
        if (p.read != Read::Indices) {
          pos += size;
          continue;
        }
        const std::uint64_t corners = count_at(p.count_type);
        pos += size;
        if (corners > (m_bytes.size() - pos) / p.type.size)
          return fail(byte(start), item(e, i, p) + ": corner count " + std::to_string(corners) +
                                 ", more than the rest of the file can hold");
        pos += corners * p.type.size;
      }
    }
    if (e.kind == PlyElement::Face) break;
  }
  return true;
}

}  // namespace

// Finds by fuzzing and review: OpenMesh loops on a damaged header, reserves for any element
// count, pushes any corner count ("-1" or 4294967295: 16 GiB) and goes on after a failed read
// with a stale one; in binary files it reads no bytes for types it cannot convert.
bool check_ply_file(const std::string& bytes, const std::string& display_name,
                    Diagnostics& diagnostics) {
  return PlyChecker(bytes, display_name, diagnostics).run();
}

}  // namespace relrad
