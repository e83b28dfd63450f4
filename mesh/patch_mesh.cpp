#include "mesh/patch_mesh.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace relrad {

Eigen::Vector3d PatchMesh::point(int vertex) const {
  const TriMesh::Point& p = m_mesh.point(TriMesh::VertexHandle(vertex));
  return {p[0], p[1], p[2]};
}

void PatchMesh::append(const TriMesh& surface_mesh, int material,
                       const std::string& surface_name) {
  const int surface_index = static_cast<int>(m_surface_names.size());
  m_surface_names.push_back(surface_name);
  m_surface_first_vertex.push_back(vertex_count());
  std::vector<TriMesh::VertexHandle> handles(surface_mesh.n_vertices());
  for (TriMesh::VertexHandle v : surface_mesh.vertices())
    handles[v.idx()] = m_mesh.add_vertex(surface_mesh.point(v));
  for (TriMesh::FaceHandle f : surface_mesh.faces()) {
    std::array<TriMesh::VertexHandle, 3> fv;
    int k = 0;
    for (TriMesh::VertexHandle v : surface_mesh.fv_range(f)) fv[k++] = handles[v.idx()];
    if (!m_mesh.add_face(fv[0], fv[1], fv[2]).is_valid()) {
      // OpenMesh refuses faces that would be non-manifold; such a face gets its own vertices
      // so that face index = patch index holds for every input face.
      // A copy: add_vertex may reallocate the storage m_mesh.point() refers to.
      for (auto& h : fv) h = m_mesh.add_vertex(TriMesh::Point(m_mesh.point(h)));
      m_mesh.add_face(fv[0], fv[1], fv[2]);
    }
    std::array<Eigen::Vector3d, 3> p;
    for (int i = 0; i < 3; ++i) p[i] = point(fv[i].idx());
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double norm = cross.norm();
    m_material.push_back(material);
    m_surface.push_back(surface_index);
    m_area.push_back(0.5 * norm);
    m_normal.push_back(norm > 0 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::Zero());
    m_centroid.push_back((p[0] + p[1] + p[2]) / 3.0);
    m_triangle.push_back({fv[0].idx(), fv[1].idx(), fv[2].idx()});
    m_patch.push_back(static_cast<int>(m_patch.size()));
    // Newest vertex opposite the longest edge: bisecting the longest edge first keeps the
    // children's angles bounded below by half the parent's smallest angle (Rivara).
    int longest = 0;
    double length = -1.0;
    for (int k = 0; k < 3; ++k) {
      const double l = (p[(k + 2) % 3] - p[(k + 1) % 3]).squaredNorm();
      if (l > length) length = l, longest = k;
    }
    m_newest.push_back(static_cast<unsigned char>(longest));
    m_total_area += 0.5 * norm;
  }
}

void PatchMesh::set_patches(std::vector<int> patch) {
  if (patch.size() != m_patch.size()) throw std::invalid_argument("set_patches: size mismatch");
  m_patch = std::move(patch);
}

void PatchMesh::set_newest(std::vector<unsigned char> newest) {
  if (newest.size() != m_newest.size()) throw std::invalid_argument("set_newest: size mismatch");
  m_newest = std::move(newest);
}

double edge_for_patch_count(double total_area_m2, int patch_count) {
  // An equilateral triangle of edge e has area sqrt(3)/4 e^2.
  if (patch_count <= 0 || total_area_m2 <= 0) return 0.0;
  return std::sqrt(4.0 * total_area_m2 / (std::sqrt(3.0) * patch_count));
}

}  // namespace relrad
