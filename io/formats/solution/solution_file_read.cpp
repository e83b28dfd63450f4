// Reading the solution file back (written by solution_file.cpp): every problem becomes an
// InputError naming the file; VTK's own messages are collected, never printed.
#include <algorithm>
#include <optional>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>

#include "io/diagnostics.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "io/formats/solution/solution_file_detail.hpp"
#include "mesh/geometric_range.hpp"

namespace relrad {

namespace {

namespace fs = std::filesystem;

vtkSmartPointer<vtkPolyData> read_polydata(const fs::path& file) {
  detail::VtkMessages messages;
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  messages.observe(reader);
  reader->SetReaderErrorObserver(messages.command());
  reader->SetParserErrorObserver(messages.command());
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* output = reader->GetOutput();
  // Error code 0 is vtkErrorCode::NoError (vtkErrorCode.h is in VTK::CommonMisc, not linked).
  if (!messages.errors.empty() || reader->GetErrorCode() != 0 || !output)
    detail::fail_input(file, "corrupted: VTK cannot read it: " +
                   (messages.errors.empty()
                        ? "reader error code " + std::to_string(reader->GetErrorCode())
                        : messages.errors.front()));
  return output;
}

/// The first value of a string field, or "unknown" (for messages about files that are wrong).
std::string text_or_unknown(vtkFieldData* fd, const char* name) {
  vtkStringArray* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(name));
  return a && a->GetNumberOfValues() > 0 ? std::string(a->GetValue(0)) : "unknown";
}

/// Checks the layout of a read file and rebuilds the Solution from it. Problems are collected in
/// m_diagnostics so that one run names every missing or mis-sized array.
class SolutionReader {
 public:
  SolutionReader(const fs::path& file, vtkPolyData* poly) : m_file(file), m_poly(poly) {}
  Solution read();

 private:
  void error(const std::string& place, const std::string& message) {
    m_diagnostics.error(m_file.string(), place, message);
  }
  void throw_if_errors() {
    if (m_diagnostics.has_errors()) throw InputError(m_diagnostics);
  }
  vtkAbstractArray* field(const char* name, int min_tuples = 1);
  std::optional<double> number(const char* name);
  std::vector<double> numbers(const char* name);
  std::vector<std::string> texts(const char* name, bool allow_empty = false);
  std::string text(const char* name);
  template <class Array>
  Array* array(vtkDataSetAttributes* attributes, const char* location, const char* name,
               int components, vtkIdType tuples);
  Eigen::MatrixXf matrix(vtkDataSetAttributes* attributes, const char* location,
                         const char* name, vtkIdType tuples, int bins);
  void check_version();
  void read_grid(Scene& scene);
  void read_materials(Scene& scene);
  void read_report(SolverReport& report);
  void read_mesh(Scene& scene);
  void read_patches(PatchMesh& mesh);

  fs::path m_file;
  vtkPolyData* m_poly;
  Diagnostics m_diagnostics;
  // Raw mesh as stored, for the checksum and to verify the rebuilt PatchMesh.
  std::vector<double> m_xyz;
  std::vector<int> m_face_ids;  // v0 v1 v2 material surface per face
};

vtkAbstractArray* SolutionReader::field(const char* name, int min_tuples) {
  vtkFieldData* fd = m_poly->GetFieldData();
  vtkAbstractArray* a = fd ? fd->GetAbstractArray(name) : nullptr;
  if (!a) error(std::string("field data/") + name, "missing");
  else if (a->GetNumberOfComponents() != 1 || a->GetNumberOfTuples() < min_tuples)
    error(std::string("field data/") + name, "has " + std::to_string(a->GetNumberOfTuples()) +
                                                 " values of " +
                                                 std::to_string(a->GetNumberOfComponents()) +
                                                 " components, expected at least " +
                                                 std::to_string(min_tuples) + " single values");
  else return a;
  return nullptr;
}

std::vector<double> SolutionReader::numbers(const char* name) {
  vtkDataArray* a = vtkDataArray::SafeDownCast(field(name, 0));
  std::vector<double> v;
  if (a)
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) v.push_back(a->GetTuple1(i));
  else if (m_poly->GetFieldData() && m_poly->GetFieldData()->GetAbstractArray(name))
    error(std::string("field data/") + name, "is not numeric");
  return v;
}

std::optional<double> SolutionReader::number(const char* name) {
  const std::vector<double> v = numbers(name);
  if (v.size() == 1) return v.front();
  if (!v.empty()) error(std::string("field data/") + name, "expected one value");
  return std::nullopt;
}

std::vector<std::string> SolutionReader::texts(const char* name, bool allow_empty) {
  vtkStringArray* a = vtkStringArray::SafeDownCast(field(name, allow_empty ? 0 : 1));
  std::vector<std::string> v;
  if (a)
    for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i) v.push_back(a->GetValue(i));
  return v;
}

std::string SolutionReader::text(const char* name) {
  const std::vector<std::string> v = texts(name);
  return v.empty() ? std::string() : v.front();
}

template <class Array>
Array* SolutionReader::array(vtkDataSetAttributes* attributes, const char* location,
                             const char* name, int components, vtkIdType tuples) {
  const std::string place = std::string(location) + " data/" + name;
  vtkAbstractArray* raw = attributes->GetAbstractArray(name);
  Array* a = Array::SafeDownCast(raw);
  if (!raw) error(place, "missing");
  else if (!a) error(place, std::string("has type ") + raw->GetDataTypeAsString() +
                                ", expected " + vtkSmartPointer<Array>::New()->GetDataTypeAsString());
  else if (a->GetNumberOfComponents() != components || a->GetNumberOfTuples() != tuples)
    error(place, "has " + std::to_string(a->GetNumberOfTuples()) + " x " +
                     std::to_string(a->GetNumberOfComponents()) + " values, expected " +
                     std::to_string(tuples) + " x " + std::to_string(components));
  else return a;
  return nullptr;
}

Eigen::MatrixXf SolutionReader::matrix(vtkDataSetAttributes* attributes, const char* location,
                                       const char* name, vtkIdType tuples, int bins) {
  vtkFloatArray* a = array<vtkFloatArray>(attributes, location, name, bins, tuples);
  Eigen::MatrixXf m(tuples, bins);
  if (!a) return m;
  // VTK stores tuple after tuple (row-major); Eigen's matrices are column-major.
  m = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      a->GetPointer(0), tuples, bins);
  return m;
}

void SolutionReader::check_version() {
  vtkFieldData* fd = m_poly->GetFieldData();
  if (!fd || !fd->GetAbstractArray("relrad_format_version"))
    detail::fail_input(m_file, detail::not_a_solution_message);
  const std::optional<double> version = number("relrad_format_version");
  throw_if_errors();
  if (*version != solution_format_version) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "solution file format version %g (written by relrad %s); this relrad (%s) "
                  "reads version %d: solve the scene again",
                  *version, text_or_unknown(fd, "relrad_version").c_str(), RELRAD_VERSION,
                  solution_format_version);
    detail::fail_input(m_file, text);
  }
}

void SolutionReader::read_grid(Scene& scene) {
  const std::vector<double> edges = numbers("bin_edges_nm");
  throw_if_errors();
  if (edges.size() < 2) detail::fail_input(m_file, "field data/bin_edges_nm: needs at least 2 edges");
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (!(edges[i] > edges[i - 1]) || !(edges[0] > 0))
      detail::fail_input(m_file, "field data/bin_edges_nm: edges must be positive and increasing");
  // WavelengthGrid has no edge setter: rebuild it from its ends and count, then require the very
  // same edges, so that no bin moves by even one ulp.
  scene.grid = WavelengthGrid(edges.front(), edges.back(), static_cast<int>(edges.size()) - 1);
  if (scene.grid.edges_nm() != edges)
    detail::fail_input(m_file, "field data/bin_edges_nm: not the log-spaced grid relrad builds from " +
                     std::to_string(edges.front()) + "-" + std::to_string(edges.back()) + " nm");
  if (const auto beta = number("max_beta")) scene.max_beta = *beta;
}

void SolutionReader::read_materials(Scene& scene) {
  const std::vector<std::string> names = texts("materials");
  const std::vector<std::string> reflectance = texts("material_reflectance");
  const std::vector<std::string> emission = texts("material_emission");
  if (reflectance.size() != names.size() || emission.size() != names.size()) {
    error("field data/materials", "the material fields have different lengths");
    return;
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    Material m;
    m.name = names[i];
    const std::string place = "field data/material_*[" + std::to_string(i) + "] (" + m.name + ")";
    try {
      m.reflectance = detail::spectrum_from_json(nlohmann::json::parse(reflectance[i]));
      const nlohmann::json e = nlohmann::json::parse(emission[i]);
      if (!e.is_null()) m.emission = detail::spectrum_from_json(e);
    } catch (const std::exception& e) {
      error(place, std::string("bad spectrum: ") + e.what());
    }
    scene.materials.push_back(std::move(m));
  }
}

void SolutionReader::read_report(SolverReport& r) {
  auto get = [&](const char* name, auto& member) {
    if (const auto v = number(name)) member = static_cast<std::decay_t<decltype(member)>>(*v);
  };
  r.method = text("solver_method");
  r.stop_reason = text("solver_stop_reason");
  get("solver_iterations", r.iterations);
  get("solver_max_iterations", r.max_iterations);
  get("solver_residual", r.residual);
  get("solver_tolerance", r.tolerance);
  get("solver_links", r.links);
  get("solver_rays", r.rays);
  get("solver_threads", r.threads);
  if (vtkAbstractArray* seed = field("solver_seed")) r.seed = seed->GetVariantValue(0).ToTypeUInt64();
  get("time_form_factors_s", r.form_factor_seconds);
  get("time_visibility_s", r.visibility_seconds);
  get("time_solve_s", r.solve_seconds);
  get("time_total_s", r.total_seconds);
  get("peak_memory_mb", r.peak_memory_mb);
  get("solver_emitted_w", r.emitted_w);
  get("solver_absorbed_w", r.absorbed_w);
  get("solver_absorbed_back_w", r.absorbed_back_w);
  get("solver_escaped_w", r.escaped_w);
}

/// Reads points, triangles and per-face material and surface into m_xyz and m_face_ids.
void SolutionReader::read_mesh(Scene& scene) {
  vtkPoints* points = m_poly->GetPoints();
  const vtkIdType vertices = points ? points->GetNumberOfPoints() : 0;
  if (points && !vtkDoubleArray::SafeDownCast(points->GetData()))
    error("points", "not double precision");
  bool reported = false;  // the first point outside the geometric range (Embree would abort)
  for (vtkIdType v = 0; v < vertices; ++v) {
    double p[3];
    points->GetPoint(v, p);
    m_xyz.insert(m_xyz.end(), p, p + 3);
    const std::string why = reported ? "" : point_range_problem({p[0], p[1], p[2]});
    if (!why.empty()) error("points", "point " + std::to_string(v) + ": " + why), reported = true;
  }
  if (m_poly->GetNumberOfVerts() + m_poly->GetNumberOfLines() + m_poly->GetNumberOfStrips() > 0)
    error("cells", "only triangles (Polys) are expected");
  vtkCellArray* polys = m_poly->GetPolys();
  const vtkIdType faces = polys ? polys->GetNumberOfCells() : 0;
  vtkCellData* cd = m_poly->GetCellData();
  vtkIntArray* material = array<vtkIntArray>(cd, "cell", "material", 1, faces);
  vtkIntArray* surface = array<vtkIntArray>(cd, "cell", "surface", 1, faces);
  const std::vector<std::string> surface_names = texts("surface_names", true);
  throw_if_errors();
  for (vtkIdType f = 0; f < faces; ++f) {
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    polys->GetCellAtId(f, n, ids);
    const int m = material->GetValue(f), s = surface->GetValue(f);
    if (n != 3 || std::any_of(ids, ids + n, [&](vtkIdType i) { return i < 0 || i >= vertices; }))
      detail::fail_input(m_file, "cell " + std::to_string(f) + ": not a triangle of existing points");
    if (m < 0 || m >= static_cast<int>(scene.materials.size()) || s < 0 ||
        s >= static_cast<int>(surface_names.size()))
      detail::fail_input(m_file, "cell " + std::to_string(f) + ": material or surface index out of range");
    m_face_ids.insert(m_face_ids.end(), {static_cast<int>(ids[0]), static_cast<int>(ids[1]),
                                         static_cast<int>(ids[2]), m, s});
  }
}

/// Rebuild the PatchMesh surface by surface with PatchMesh::append, as build_patch_mesh made it,
/// so that face index = patch index and vertex index = point index hold; verified afterwards.
/// append adds each surface's vertices as one block, so surface s owns the vertices from the end
/// of surface s-1's block up to its highest referenced vertex (unreferenced ones included).
PatchMesh rebuild_mesh(const fs::path& file, const std::vector<double>& xyz,
                       const std::vector<int>& face_ids, const std::vector<std::string>& names) {
  const int vertices = static_cast<int>(xyz.size() / 3);
  const int faces = static_cast<int>(face_ids.size() / 5);
  PatchMesh mesh;
  int face = 0, first_vertex = 0;
  for (int s = 0; s < static_cast<int>(names.size()); ++s) {
    const int begin = face;
    int end_vertex = first_vertex, material = 0;
    for (; face < faces && face_ids[5 * face + 4] == s; ++face) {
      material = face_ids[5 * face + 3];
      if (face_ids[5 * face + 3] != face_ids[5 * begin + 3])
        detail::fail_input(file, "surface \"" + names[s] + "\" has faces of different materials");
      for (int k = 0; k < 3; ++k) end_vertex = std::max(end_vertex, face_ids[5 * face + k] + 1);
    }
    if (s + 1 == static_cast<int>(names.size())) end_vertex = vertices;
    TriMesh surface;
    for (int v = first_vertex; v < end_vertex; ++v)
      surface.add_vertex(TriMesh::Point(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]));
    for (int f = begin; f < face; ++f) {
      std::array<TriMesh::VertexHandle, 3> fv;
      for (int k = 0; k < 3; ++k) {
        const int local = face_ids[5 * f + k] - first_vertex;
        if (local < 0) detail::fail_input(file, "cell " + std::to_string(f) + " uses a vertex of another surface");
        fv[k] = TriMesh::VertexHandle(local);
      }
      if (!surface.add_face(fv[0], fv[1], fv[2]).is_valid())
        detail::fail_input(file, "cell " + std::to_string(f) + ": the mesh cannot be rebuilt (non-manifold)");
    }
    mesh.append(surface, material, names[s]);
    first_vertex = end_vertex;
  }
  if (face != faces)
    detail::fail_input(file, "cell " + std::to_string(face) + ": faces are not grouped by increasing surface");
  // The stored order must come back exactly; anything else is a relrad bug or a foreign file.
  bool same = mesh.face_count() == faces && mesh.vertex_count() == vertices;
  for (int f = 0; same && f < faces; ++f) {
    const std::array<int, 3> t = mesh.triangle(f);
    same = t[0] == face_ids[5 * f] && t[1] == face_ids[5 * f + 1] && t[2] == face_ids[5 * f + 2];
  }
  for (int v = 0; same && v < vertices; ++v)
    same = mesh.point(v) == Eigen::Vector3d(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
  if (!same) detail::fail_input(file, "the patch mesh cannot be rebuilt in the stored face and vertex order");
  return mesh;
}

/// The cell array `patch` (files before it have none: every element its own patch), each value
/// a face index.
void SolutionReader::read_patches(PatchMesh& mesh) {
  vtkCellData* cd = m_poly->GetCellData();
  if (!cd->GetAbstractArray("patch")) return;
  const int faces = mesh.face_count();
  vtkIntArray* a = array<vtkIntArray>(cd, "cell", "patch", 1, faces);
  throw_if_errors();
  std::vector<int> patch(faces);
  for (int f = 0; f < faces; ++f) {
    patch[f] = a->GetValue(f);
    if (patch[f] < 0 || patch[f] >= faces)
      detail::fail_input(m_file, "cell data/patch: cell " + std::to_string(f) + " names patch " +
                                     std::to_string(patch[f]) + ", not a cell index");
  }
  mesh.set_patches(std::move(patch));
}

Solution SolutionReader::read() {
  check_version();
  Solution s;
  read_grid(s.scene);
  read_materials(s.scene);
  throw_if_errors();
  read_mesh(s.scene);
  const vtkIdType faces = static_cast<vtkIdType>(m_face_ids.size() / 5);
  const vtkIdType vertices = static_cast<vtkIdType>(m_xyz.size() / 3);
  const int bins = s.scene.grid.bins();
  vtkCellData* cd = m_poly->GetCellData();
  s.reflected = matrix(cd, "cell", "reflected", faces, bins);
  s.emitted = matrix(cd, "cell", "emission", faces, bins);
  s.vertex_reflected = matrix(m_poly->GetPointData(), "point", "reflected", vertices, bins);
  // Derived arrays: not needed to rebuild the Solution, but part of the layout ParaView users see.
  for (const char* name : {"radiosity", "reflectance"})
    array<vtkFloatArray>(cd, "cell", name, bins, faces);
  array<vtkFloatArray>(cd, "cell", "luminance", 1, faces);
  array<vtkFloatArray>(cd, "cell", "srgb", 3, faces);
  array<vtkDoubleArray>(cd, "cell", "area", 1, faces);
  array<vtkDoubleArray>(cd, "cell", "normal", 3, faces);
  read_report(s.report);
  s.scene.source_file = text("scene_file");
  s.scene.source_hash = text("scene_hash");
  s.scene.warnings = texts("scene_warnings", true);
  const std::string checksum = text("content_checksum");
  const std::string meshing = text("meshing_report");
  const std::vector<std::string> surface_names = texts("surface_names", true);
  texts("units");
  texts("extension_policies", true);
  throw_if_errors();
  try {
    s.scene.meshing = detail::meshing_from_json(nlohmann::json::parse(meshing));
  } catch (const std::exception& e) {
    detail::fail_input(m_file, std::string("field data/meshing_report: ") + e.what());
  }
  const std::uint64_t actual = detail::content_checksum(
      m_xyz, m_face_ids, {&s.reflected, &s.emitted, &s.vertex_reflected});
  if (detail::hex(actual) != checksum)
    detail::fail_input(m_file, "corrupted: its contents do not match the checksum stored when it was written");
  s.scene.mesh = rebuild_mesh(m_file, m_xyz, m_face_ids, surface_names);
  // Areas, normals and edges as the solve checked them: NaN or Inf here is a damaged file.
  for (const MeshRangeProblem& p : patch_mesh_range_problems(s.scene.mesh))
    error("cells", p.message);
  throw_if_errors();
  read_patches(s.scene.mesh);
  return s;
}

}  // namespace

Solution read_solution(const fs::path& file) {
  detail::check_solution_file(file);
  const vtkSmartPointer<vtkPolyData> poly = read_polydata(file);
  return SolutionReader(file, poly).read();
}

}  // namespace relrad
