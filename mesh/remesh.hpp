// CGAL isotropic remeshing of one surface. Internal to mesh/: the CGAL instantiation lives in
// remesh.cpp only, because it takes ~40 s and ~1.9 GB to compile.
#pragma once

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// Remesh mesh in place (CGAL::Polygon_mesh_processing::isotropic_remeshing) to edges near
/// target_edge_m (m). Border edges and edges whose dihedral angle exceeds sharp_angle_deg
/// (degrees) are constraints: first split to the target length, then protected, so the boundary
/// polygon and the creases keep their exact positions (planar pieces keep their area exactly).
/// The mesh must be a manifold triangle mesh; on return it is garbage-collected.
void remesh_isotropic(TriMesh& mesh, double target_edge_m, double sharp_angle_deg,
                      int iterations = 5);

}  // namespace relrad
