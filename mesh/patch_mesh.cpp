#include "mesh/patch_mesh.hpp"

#include <cmath>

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
    m_total_area += 0.5 * norm;
  }
}

double edge_for_patch_count(double total_area_m2, int patch_count) {
  // An equilateral triangle of edge e has area sqrt(3)/4 e^2.
  if (patch_count <= 0 || total_area_m2 <= 0) return 0.0;
  return std::sqrt(4.0 * total_area_m2 / (std::sqrt(3.0) * patch_count));
}

}  // namespace relrad
