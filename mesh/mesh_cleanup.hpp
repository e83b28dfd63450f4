// Surface clean-up before remeshing and vertex splitting after it. Internal to mesh/.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "mesh/patch_mesh.hpp"
#include "mesh/tri_mesh.hpp"

namespace relrad {

/// Return a clean copy of one surface's triangles: coincident vertices welded (within 1e-9 of
/// the surface's bounding-box diagonal d, so OBJ/STL input with unshared vertices becomes
/// connected), degenerate faces (area below 1e-12 d^2, including faces that welding collapsed)
/// and duplicate faces (the same three vertex positions, either winding) removed. Faces that
/// would make the mesh non-manifold are kept with their own copies of their vertices. Every
/// removal or repair is counted in report and warned about once per surface, naming surface_name.
TriMesh clean_surface(const TriMesh& input, const std::string& surface_name,
                      MeshingReport& report);

/// Return a copy of mesh whose vertices are split along sharp edges (angle between the two face
/// normals above sharp_angle_deg, degrees): faces share a vertex only if they are connected
/// around it through non-sharp edges. Face order is kept.
TriMesh split_sharp_vertices(const TriMesh& mesh, double sharp_angle_deg);

/// The same with the edges to split along chosen by cut (called for interior edges only): the
/// contact lines of contact_mesh.hpp, where the light is discontinuous.
TriMesh split_vertices_along(const TriMesh& mesh,
                             const std::function<bool(TriMesh::EdgeHandle)>& cut);

/// Sum of the triangle areas of mesh, m^2.
double mesh_area(const TriMesh& mesh);

/// Position of vertex v, m.
Eigen::Vector3d vertex_point(const TriMesh& mesh, TriMesh::VertexHandle v);

/// Root of i in a union-find forest (parent[i] == i at roots), halving the path on the way.
int find_root(std::vector<int>& parent, int i);

/// The three vertex positions of face f, m.
std::array<Eigen::Vector3d, 3> face_points(const TriMesh& mesh, TriMesh::FaceHandle f);

}  // namespace relrad
