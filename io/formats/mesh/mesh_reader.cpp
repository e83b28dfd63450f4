// OpenMesh's reader registry needs MeshIO.hh before any mesh type header.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "io/formats/mesh/mesh_reader.hpp"
#include "io/formats/mesh/mesh_format_check.hpp"
#include "io/guards/input_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <OpenMesh/Core/System/omstream.hh>
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

// OpenMesh reports problems (skipped faces, bad headers) on its own log streams; while a file is
// read they are collected, so they can be turned into diagnostics for that file. The streams are
// routed to one buffer once per process and never switched back: OpenMesh 9's
// multiplex_streambuf::disconnect forgets a target without deleting it, so connecting and
// disconnecting per file leaked 16 bytes a stream each time (found by fuzz_scene under LSan).
// OpenMesh writes to these streams only while reading or writing mesh files, i.e. here.
class OpenMeshLogCapture {
 public:
  OpenMeshLogCapture() : m_lock(mutex()) {
    static const bool routed = [] {
      for (OpenMesh::mostream* s : {&omerr(), &omlog(), &omout()}) {
        s->disconnect(std::cerr);
        s->disconnect(std::cout);
        s->connect(buffer());
      }
      return true;
    }();
    (void)routed;
    take();
  }
  ~OpenMeshLogCapture() { take(); }
  OpenMeshLogCapture(const OpenMeshLogCapture&) = delete;
  OpenMeshLogCapture& operator=(const OpenMeshLogCapture&) = delete;

  /// The messages so far, one per line, joined by "; ".
  std::string take() {
    for (OpenMesh::mostream* s : {&omerr(), &omlog(), &omout()}) s->flush();
    std::string joined, line;
    std::istringstream lines(buffer().str());
    while (std::getline(lines, line))
      if (!line.empty()) joined += (joined.empty() ? "" : "; ") + line;
    buffer().str("");
    return joined;
  }

 private:
  static std::ostringstream& buffer() {
    static std::ostringstream b;
    return b;
  }
  static std::mutex& mutex() {  // one reader at a time owns the buffer
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> m_lock;
};

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::string first_token(const std::string& line, std::string* rest = nullptr) {
  const auto start = line.find_first_not_of(" \t");
  if (start == std::string::npos) return "";
  const auto end = line.find_first_of(" \t\r", start);
  if (rest) {
    const auto r = end == std::string::npos ? std::string::npos : line.find_first_not_of(" \t", end);
    *rest = r == std::string::npos ? "" : line.substr(r);
    while (!rest->empty() && (rest->back() == '\r' || rest->back() == ' ')) rest->pop_back();
  }
  return line.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

void drop_isolated_vertices(TriMesh& mesh) {
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  for (const auto v : mesh.vertices())
    if (mesh.is_isolated(v)) mesh.delete_vertex(v, false);
  mesh.garbage_collection();
  mesh.release_face_status();
  mesh.release_edge_status();
  mesh.release_vertex_status();
}

// Report points outside the geometric range (non-finite ones included: the readers pass "nan"
// and "1e999" through as they parse them), before any geometry is computed from them.
bool check_points(const TriMesh& mesh, const std::string& part, const std::string& display_name,
                  Diagnostics& diagnostics) {
  int bad = 0;
  std::string example;
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    const std::string why = point_range_problem({p[0], p[1], p[2]});
    if (why.empty()) continue;
    if (bad++ == 0) example = "vertex " + std::to_string(v.idx() + 1) + ": " + why;
  }
  if (bad == 0) return true;
  diagnostics.error(display_name, "",
                    (part.empty() ? "" : "part \"" + part + "\": ") + std::to_string(bad) +
                        " vertex(es) outside the range relrad serves, e.g. " + example);
  return false;
}

struct ObjText {
  std::vector<std::string> lines;
  std::vector<int> group_of_line;   // -1 for non-face lines
  std::vector<std::string> groups;  // in order of first face
  std::vector<long> triangles;      // per group, from the face lines' vertex counts
};

// OpenMesh skips a vertex whose coordinates do not parse ("nan", "inf"), which shifts every later
// index; such lines, and coordinates outside the geometric range, are reported here by line
// number (the empty string when the line is fine).
std::string vertex_line_problem(const std::string& rest) {
  std::istringstream fields(rest);
  std::string field;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3 && fields >> field; ++i) {
    char* end = nullptr;
    p[i] = std::strtod(field.c_str(), &end);
    if (end == field.c_str() || !std::isfinite(p[i]))
      return "vertex coordinates must be finite numbers, got \"" + rest + "\"";
  }
  const std::string why = point_range_problem(p);
  return why.empty() ? why : "vertex " + why;
}

// OpenMesh 9 (Debian builds keep assertions) aborts on a face corner without a vertex index
// ("f /7 58 59": assertion !vhandles.empty(), found by fuzz_mesh), so corners are checked here:
// "i", "i/t", "i//n" or "i/t/n" with i a non-zero integer. (An index past the vertices is left
// to OpenMesh, which skips that face: a warning, see read_obj.)
bool valid_corner(const std::string& corner) {
  const std::string index = corner.substr(0, corner.find('/'));
  const std::size_t digits = index.starts_with('-') ? 1 : 0;
  if (index.size() <= digits || index.size() > 12 ||
      !std::all_of(index.begin() + static_cast<long>(digits), index.end(),
                   [](unsigned char c) { return std::isdigit(c); }))
    return false;
  return std::stol(index) != 0;
}

ObjText split_obj(std::istream& in, const std::string& display_name, Diagnostics& diagnostics) {
  ObjText text;
  std::map<std::string, int> index;
  std::string line, current = "default", rest;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string key = first_token(line, &rest);
    if (key == "v")
      if (const std::string why = vertex_line_problem(rest); !why.empty())
        diagnostics.error(display_name, std::to_string(number), why);
    if (key == "o" || key == "g") {
      current = rest.empty() ? "default" : rest;
      continue;
    }
    // The material library cannot be found from a memory stream, and materials come from the
    // scene file anyway.
    if (key == "mtllib" || key == "usemtl") continue;
    int group = -1;
    if (key == "f") {
      auto [it, added] = index.try_emplace(current, static_cast<int>(text.groups.size()));
      if (added) text.groups.push_back(current), text.triangles.push_back(0);
      group = it->second;
      // A trailing comment is no corner; OpenMesh gets the line without it.
      if (const std::size_t hash = line.find('#'); hash != std::string::npos) {
        line.erase(hash);
        rest.erase(std::min(rest.size(), rest.find('#')));
      }
      std::istringstream corners(rest);
      long count = 0;
      for (std::string c; corners >> c;) {
        ++count;
        if (!valid_corner(c))
          diagnostics.error(display_name, std::to_string(number),
                            "face corners must start with a vertex index (1-based, or negative "
                            "from the last vertex), got \"" + c.substr(0, 40) + "\"");
      }
      if (count < 3)
        diagnostics.error(display_name, std::to_string(number), "a face needs at least 3 corners");
      text.triangles[group] += std::max(0L, count - 2);
    }
    text.lines.push_back(line);
    text.group_of_line.push_back(group);
  }
  return text;
}

std::vector<MeshPart> read_obj(std::istream& in, const std::string& display_name,
                               Diagnostics& diagnostics) {
  const int errors_before = diagnostics.error_count();
  const ObjText text = split_obj(in, display_name, diagnostics);
  if (diagnostics.error_count() > errors_before) return {};
  std::vector<MeshPart> parts;
  OpenMeshLogCapture log;
  for (int g = 0; g < static_cast<int>(text.groups.size()); ++g) {
    std::string buffer;
    for (std::size_t i = 0; i < text.lines.size(); ++i)
      if (text.group_of_line[i] < 0 || text.group_of_line[i] == g) buffer += text.lines[i] + '\n';
    std::istringstream stream(buffer);
    MeshPart part{text.groups[g], {}};
    OpenMesh::IO::Options options;
    const bool ok = OpenMesh::IO::read_mesh(part.mesh, stream, ".obj", options);
    const std::string messages = log.take();
    const std::string where = "group \"" + part.name + "\": ";
    if (!ok) {
      diagnostics.error(display_name, "", where + "OpenMesh cannot read it: " + messages);
      continue;
    }
    const long lost = text.triangles[g] - static_cast<long>(part.mesh.n_faces());
    if (lost > 0)
      diagnostics.warning(display_name, "",
                          where + std::to_string(lost) + " of " +
                              std::to_string(text.triangles[g]) +
                              " triangles could not be added (non-manifold, degenerate or bad "
                              "vertex indices)" + (messages.empty() ? "" : ": " + messages));
    drop_isolated_vertices(part.mesh);
    if (part.mesh.n_faces() == 0) {
      diagnostics.error(display_name, "", where + "no usable faces");
      continue;
    }
    if (check_points(part.mesh, part.name, display_name, diagnostics))
      parts.push_back(std::move(part));
  }
  return parts;
}

bool has_nul_bytes(const std::string& bytes) { return bytes.find('\0') != std::string::npos; }

}  // namespace

const std::vector<std::string>& supported_mesh_extensions() {
  static const std::vector<std::string> extensions = {".obj", ".ply", ".off", ".stl"};
  return extensions;
}

std::vector<MeshPart> read_mesh_file(const std::filesystem::path& path,
                                     const std::string& display_name, Diagnostics& diagnostics) {
  const int errors_before = diagnostics.error_count();
  const std::string ext = lower_extension(path);
  const auto& supported = supported_mesh_extensions();
  if (std::find(supported.begin(), supported.end(), ext) == supported.end()) {
    diagnostics.error(display_name, "",
                      "unsupported mesh format \"" + ext + "\"; use .obj, .ply, .off or .stl");
    return {};
  }
  const auto read = read_input_file(path, display_name, max_mesh_file_bytes, "mesh file",
                                    diagnostics);
  if (!read) return {};
  const std::string& bytes = *read;
  if (ext == ".obj") {
    if (has_nul_bytes(bytes)) {
      diagnostics.error(display_name, "", "binary data in a text OBJ file");
      return {};
    }
    std::istringstream stream(bytes);
    auto parts = read_obj(stream, display_name, diagnostics);
    if (parts.empty() && diagnostics.error_count() == errors_before)
      diagnostics.error(display_name, "", "the mesh has no faces");
    return parts;
  }
  // OpenMesh 9 reads a file as PLY when its first line, trimmed, is "ply" or "PLY" (an upper-case
  // magic, one after a space, or one after more than 64 bytes of blanks on that line skipped
  // this check and OpenMesh looped: fuzz_mesh timeouts). The whole first line is trimmed here.
  std::string_view magic(bytes.data(), std::min(bytes.find('\n'), bytes.size()));
  const auto is_space = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!magic.empty() && is_space(magic.front())) magic.remove_prefix(1);
  while (!magic.empty() && is_space(magic.back())) magic.remove_suffix(1);
  const bool says_ply = magic == "ply" || magic == "PLY";
  if (ext == ".ply" && says_ply && !check_ply_file(bytes, display_name, diagnostics))
    return {};
  if (ext == ".off" && !check_off_file(bytes, display_name, diagnostics)) return {};
  OpenMeshLogCapture log;
  MeshPart part;
  OpenMesh::IO::Options options;
  const bool ok = OpenMesh::IO::read_mesh(part.mesh, path.string(), options);
  const std::string messages = log.take();
  if (!ok) {
    diagnostics.error(display_name, "",
                      "OpenMesh cannot read it as " + ext.substr(1) + " data" +
                          (messages.empty() ? "" : ": " + messages));
    return {};
  }
  if (!messages.empty()) diagnostics.warning(display_name, "", "OpenMesh: " + messages);
  drop_isolated_vertices(part.mesh);
  if (part.mesh.n_faces() == 0) {
    diagnostics.error(display_name, "", "no faces could be read (is it a valid " + ext.substr(1) +
                                            " file?)" + (messages.empty() ? "" : ": " + messages));
    return {};
  }
  if (!check_points(part.mesh, "", display_name, diagnostics)) return {};
  return {std::move(part)};
}

}  // namespace relrad
