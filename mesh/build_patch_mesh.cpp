// build_patch_mesh: clean, remesh (CGAL, see remesh.cpp), split creases, combine, report.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include "mesh/contact_mesh.hpp"
#include "mesh/geometric_range.hpp"
#include "mesh/grid_mesh.hpp"
#include "mesh/mesh_cleanup.hpp"
#include "mesh/patch_mesh.hpp"
#include "mesh/remesh.hpp"

namespace relrad {

namespace {

/// Meshing work counted in expected faces (area / edge^2 per surface remeshed), reported to
/// MeshingOptions::progress as a fraction of the planned total. Thread-safe.
class MeshingProgress {
 public:
  explicit MeshingProgress(const std::function<void(double)>& report) : m_report(report) {}
  void plan(double faces) { m_total += faces; }
  void add(double faces) {
    if (!m_report) return;
    const double done = m_done.fetch_add(faces) + faces;
    m_report(m_total > 0 ? std::min(done / m_total, 1.0) : 1.0);
  }
  void finish() {
    if (m_report) m_report(1.0);
  }

 private:
  const std::function<void(double)>& m_report;
  double m_total = 0.0;
  std::atomic<double> m_done{0.0};
};

/// Expected faces of a surface remeshed at edge (m): its area over an edge's square; a surface
/// kept as it is costs its triangles.
double meshing_work(const TriMesh& clean, double edge) {
  return edge > 0 ? mesh_area(clean) / (edge * edge) : static_cast<double>(clean.n_faces());
}

/// Grids above this many faces (2^26, about 10 GB of patch mesh and links) are left to CGAL,
/// whose meshing the memory guard watches.
constexpr long grid_face_cap = 1L << 26;

/// Appends from's vertices and faces to into (no vertex shared between them).
void append_mesh(TriMesh& into, const TriMesh& from) {
  const int base = static_cast<int>(into.n_vertices());
  for (TriMesh::VertexHandle v : from.vertices()) into.add_vertex(from.point(v));
  for (TriMesh::FaceHandle f : from.faces()) {
    std::array<TriMesh::VertexHandle, 3> v;
    int k = 0;
    for (TriMesh::VertexHandle w : from.fv_range(f)) v[k++] = TriMesh::VertexHandle(base + w.idx());
    into.add_face(v[0], v[1], v[2]);
  }
}

TriMesh mesh_surface(const TriMesh& clean, double target, const MeshingOptions& options,
                     const SurfaceContacts& contacts);

/// The part meshed along its lines without CGAL's grading (contact_mesh.hpp), and along its
/// grading lines; without the grading lines when that fails, so that the contact lines stay.
std::optional<TriMesh> ungraded_contact_mesh(const ContactPart& part, double target) {
  if (std::optional<TriMesh> mesh = contact_mesh(part.mesh, part.segments, target, grid_face_cap, false, part.grading))
    return mesh;
  if (part.grading.empty()) return std::nullopt;
  return contact_mesh(part.mesh, part.segments, target, grid_face_cap, false);
}

/// A surface of several planes with contact lines in some: each such plane meshed along its
/// lines (contact_mesh.hpp), the other faces as a surface without contacts. nullopt when a
/// plane's constrained mesh fails (the caller meshes the surface whole).
std::optional<TriMesh> mesh_by_parts(double target, const MeshingOptions& options,
                                     const SurfaceContacts& contacts) {
  TriMesh out, rest = contacts.rest;
  for (const ContactPart& part : contacts.parts) {
    // A plane smaller than an element (a chair leg's side where a rail meets it) would get
    // triangles for its contact lines alone; it is meshed with the rest, unless it holds a
    // slot an emitter lights (grading lines: a window frame's side by its reveal), whose
    // elements follow the gap's width, not the element size.
    if (mesh_area(part.mesh) < 0.25 * target * target && part.grading.empty()) {
      append_mesh(rest, part.mesh);
      continue;
    }
    std::optional<TriMesh> mesh = ungraded_contact_mesh(part, target);
    if (!mesh) return std::nullopt;
    append_mesh(out, *mesh);
  }
  if (rest.n_faces() > 0) append_mesh(out, mesh_surface(rest, target, options, {}));
  return out;
}

/// One surface meshed at target (m; <= 0 keeps its triangles), creases split. A planar surface
/// that others stand on is meshed along its contact lines (contact_mesh.hpp), so that no element
/// straddles the line between lit floor and the dark under a block, and so is each such plane
/// of a surface of several; surfaces made of quadrilaterals (rectangles, boxes, OBJ quads)
/// become a structured grid (grid_mesh.hpp), in a small fraction of CGAL's time; the rest are
/// remeshed isotropically by CGAL.
TriMesh mesh_surface(const TriMesh& clean, double target, const MeshingOptions& options,
                     const SurfaceContacts& contacts) {
  const double sharp_angle_deg = options.sharp_angle_deg;
  if (target > 0 && contacts.parts.size() == 1 && contacts.rest.n_faces() == 0) {
    // CGAL's graded mesh where it stays within 4x of the faces of the area and of the contact
    // lines (a block on a floor); where many close lines (window frames 1 mm before the glass,
    // the legs of 60 desks and chairs) would make it grade far beyond that, the ungraded one.
    const ContactPart& part = contacts.parts[0];
    const double budget = 4.0 * (3.0 * mesh_area(clean) / (target * target) + part.segments.size() + part.grading.size());
    if (std::optional<TriMesh> mesh = contact_mesh(clean, part.segments, target,
                                                   static_cast<long>(std::min<double>(budget, grid_face_cap)),
                                                   true, part.grading))
      return split_sharp_vertices(*mesh, sharp_angle_deg);
    if (std::optional<TriMesh> mesh = ungraded_contact_mesh(part, target))
      return split_sharp_vertices(*mesh, sharp_angle_deg);
  } else if (target > 0 && !contacts.parts.empty()) {
    if (std::optional<TriMesh> mesh = mesh_by_parts(target, options, contacts))
      return split_sharp_vertices(*mesh, sharp_angle_deg);
  }
  if (target > 0 && options.grid)
    if (std::optional<TriMesh> grid = grid_mesh(clean, target, grid_face_cap))
      return split_sharp_vertices(*grid, sharp_angle_deg);
  TriMesh mesh = clean;
  if (target > 0 && mesh.n_faces() > 0) remesh_isotropic(mesh, target, sharp_angle_deg);
  return split_sharp_vertices(mesh, sharp_angle_deg);
}

/// Per surface, its contacts (contact_mesh.hpp) when options.contacts; the tolerance is 1e-5
/// of the scene's bounding-box diagonal (0.01 mm in a 1 m box). Overlays count up to
/// covering_gap_of_diagonal of it (1 mm), the solver's default smallest element: the penumbra
/// of a gap that narrow is below what any element resolves, so the outline is a sharp shadow
/// line.
std::vector<SurfaceContacts> all_contacts(const std::vector<TriMesh>& clean,
                                          const std::vector<Surface>& surfaces,
                                          const MeshingOptions& options) {
  std::vector<SurfaceContacts> contacts(clean.size());
  if (!options.contacts) return contacts;
  Eigen::AlignedBox3d box;
  for (const TriMesh& m : clean) box.extend(mesh_bounds(m));
  if (box.isEmpty()) return contacts;
  const double diagonal = box.diagonal().norm(), tolerance = 1e-5 * diagonal;
  std::vector<unsigned char> emits;
  for (const Surface& surface : surfaces) emits.push_back(surface.emits);
  const SurfaceIndex index = surface_index(clean, std::move(emits));
  tbb::parallel_for(std::size_t{0}, clean.size(), [&](std::size_t s) {
    contacts[s] = surface_contacts(clean, index, static_cast<int>(s), tolerance,
                                   covering_gap_of_diagonal * diagonal);
  });
  return contacts;
}

/// Edge-length statistics of the final mesh; the fraction near target counts only edges of
/// surfaces that were remeshed (target_of_surface > 0).
void edge_statistics(const PatchMesh& patches, const std::vector<double>& target_of_surface,
                     MeshingReport& report) {
  const TriMesh& mesh = patches.mesh();
  std::vector<double> lengths;
  int with_target = 0, within = 0;
  for (TriMesh::EdgeHandle e : mesh.edges()) {
    const double length = mesh.calc_edge_length(e);
    lengths.push_back(length);
    TriMesh::HalfedgeHandle h = mesh.halfedge_handle(e, 0);
    if (mesh.is_boundary(h)) h = mesh.opposite_halfedge_handle(h);
    const double target = target_of_surface[patches.surface(mesh.face_handle(h).idx())];
    if (target <= 0) continue;
    ++with_target;
    if (length >= 0.5 * target && length <= 1.5 * target) ++within;
  }
  if (lengths.empty()) return;
  const auto middle = lengths.begin() + lengths.size() / 2;
  std::nth_element(lengths.begin(), middle, lengths.end());
  report.edge_median_m = *middle;
  report.edge_min_m = *std::min_element(lengths.begin(), lengths.end());
  report.edge_max_m = *std::max_element(lengths.begin(), lengths.end());
  report.edge_within_target = with_target > 0 ? static_cast<double>(within) / with_target : 0.0;
}

/// Remesh the surfaces listed in automatic to one common edge so that, together with
/// fixed_faces, the mesh has about patch_count faces. CGAL's count for a given edge is not
/// predictable to better than ~10%, so the edge is rescaled by (count / wanted)^(1/p) and the
/// surfaces remeshed again from their clean input; the closest result is kept.
void mesh_to_patch_count(const std::vector<TriMesh>& clean, const std::vector<int>& automatic,
                         int fixed_faces, const MeshingOptions& options,
                         const std::vector<SurfaceContacts>& contacts,
                         std::vector<TriMesh>& meshed, std::vector<double>& target,
                         MeshingReport& report, MeshingProgress& progress) {
  const int wanted = std::max(options.patch_count - fixed_faces, 2 * static_cast<int>(automatic.size()));
  if (wanted != options.patch_count - fixed_faces)
    report.warnings.push_back("patch count " + std::to_string(options.patch_count) +
                              " is below the " + std::to_string(fixed_faces) +
                              " patches of surfaces with their own edge length");
  double area = 0.0;
  for (int i : automatic) area += mesh_area(clean[i]);
  // CGAL's remeshing leaves edges shorter than its target: median 0.885 x target on both the
  // Cornell box (10k patches) and the street (6k), i.e. 1.28x the faces of equilateral
  // triangles at the target. Starting from that usually saves one of the passes below.
  constexpr double cgal_edge_ratio = 0.885;
  double edge = edge_for_patch_count(area, wanted) / cgal_edge_ratio;
  int best_error = -1, best_count = 0, last_count = 0;
  double last_edge = 0.0;
  // Planned: two passes at the first edge (most scenes need one or two).
  for (int i : automatic) progress.plan(2 * meshing_work(clean[i], edge));
  constexpr int max_passes = 4;
  for (int pass = 1; pass <= max_passes; ++pass) {
    std::vector<TriMesh> trial(automatic.size());
    // Surfaces are remeshed independently (each result depends only on its own input), so in
    // parallel: the same meshes for any thread count.
    tbb::parallel_for(std::size_t{0}, automatic.size(), [&](std::size_t k) {
      trial[k] = mesh_surface(clean[automatic[k]], edge, options, contacts[automatic[k]]);
      if (pass <= 2) progress.add(meshing_work(clean[automatic[k]], edge));
    });
    int count = 0;
    for (const TriMesh& m : trial) count += static_cast<int>(m.n_faces());
    const int error = std::abs(count - wanted);
    if (best_error < 0 || error < best_error) {
      best_error = error;
      best_count = count;
      for (std::size_t k = 0; k < automatic.size(); ++k) {
        meshed[automatic[k]] = std::move(trial[k]);
        target[automatic[k]] = edge;
      }
      report.patch_count_edge_m = edge;
      report.patch_count_passes = pass;
    }
    // 2% leaves margin inside the promised 5% for the faces of fixed surfaces.
    if (error <= 0.02 * wanted || count == 0) break;
    // count ~ k edge^-p: p = 2 for surfaces far larger than the edge, less where small ones are
    // held at their minimum (two triangles per quad of a desk's edge), so p is fitted from the
    // last two passes (within [0.3, 3]) rather than taken as 2.
    double power = 2.0;
    if (last_count > 0 && last_count != count && last_edge != edge)
      power = std::clamp(-std::log(static_cast<double>(count) / last_count) / std::log(edge / last_edge),
                         0.3, 3.0);
    last_count = count;
    last_edge = edge;
    edge *= std::pow(static_cast<double>(count) / wanted, 1.0 / power);
  }
  // Small polygons keep at least two triangles each and contact lines need theirs: a count
  // below what they need cannot be met, and a user who asked for it should know.
  if (best_error > 0.05 * wanted)
    report.warnings.push_back("patch count " + std::to_string(options.patch_count) +
                              " not reached: the closest mesh has " +
                              std::to_string(best_count + fixed_faces) +
                              " patches (small polygons keep two triangles each; contact lines and "
                              "the grading lines of lit slots need their own)");
}

}  // namespace

PatchMesh build_patch_mesh(std::vector<Surface> surfaces, MeshingReport& report,
                           const MeshingOptions& options) {
  const std::size_t n = surfaces.size();
  std::vector<TriMesh> clean(n), meshed(n);
  std::vector<double> target(n, 0.0);
  std::vector<int> automatic;
  int fixed_faces = 0;
  MeshingProgress progress(options.progress);
  for (std::size_t i = 0; i < n; ++i) {
    clean[i] = clean_surface(surfaces[i].mesh, surfaces[i].name, report);
    if (clean[i].n_faces() == 0)
      report.warnings.push_back("surface '" + surfaces[i].name + "' has no faces");
    if (surfaces[i].target_edge_m > 0 || options.patch_count <= 0)
      progress.plan(meshing_work(clean[i], surfaces[i].target_edge_m));
  }
  const std::vector<SurfaceContacts> contacts = all_contacts(clean, surfaces, options);
  for (std::size_t i = 0; i < n; ++i) {
    if (surfaces[i].target_edge_m <= 0 && options.patch_count > 0) {
      automatic.push_back(static_cast<int>(i));
      continue;
    }
    target[i] = std::max(surfaces[i].target_edge_m, 0.0);
    meshed[i] = mesh_surface(clean[i], target[i], options, contacts[i]);
    fixed_faces += static_cast<int>(meshed[i].n_faces());
    progress.add(meshing_work(clean[i], target[i]));
  }
  if (!automatic.empty())
    mesh_to_patch_count(clean, automatic, fixed_faces, options, contacts, meshed, target, report,
                        progress);

  PatchMesh patches;
  for (std::size_t i = 0; i < n; ++i)
    patches.append(meshed[i], surfaces[i].material, surfaces[i].name);
  edge_statistics(patches, target, report);
  progress.finish();
  return patches;
}

}  // namespace relrad
