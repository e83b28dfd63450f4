// Structured meshing of surfaces made of parallelograms (rectangles, boxes, OBJ quads): the cheap
// base mesh. Internal to mesh/; CGAL's isotropic remeshing (remesh.hpp) stays for the rest.
#pragma once

#include <optional>

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// Mesh clean (a surface after clean_surface) as a structured grid when every face pairs with a
/// neighbour (across its longest edge first) into a convex quadrilateral, planar within 1
/// degree, with no corner below 17 degrees; sides linked by the quads (opposite or shared) lie
/// within 2x of each other in length. Grid points lie on the input triangles (piecewise linear in
/// the quad's parameters), so a quad that is not quite planar keeps its shape.
/// Each quad becomes n_u x n_v cells, n = max(1, round(length / target_edge_m)) for the longest
/// of its linked sides, each cell two triangles split along its shorter diagonal.
/// Shared sides get one set of division points, so the grid is conforming. Face orientation is kept. Returns nullopt (mesh it with CGAL) when a face
/// does not pair, or when the grid would exceed max_faces faces.
std::optional<TriMesh> grid_mesh(const TriMesh& clean, double target_edge_m, long max_faces);

/// The number of faces grid_mesh(clean, target_edge_m, ...) makes, or -1 when clean is not made
/// of such quads; computed without meshing (the patch-count search uses it).
long grid_face_count(const TriMesh& clean, double target_edge_m);

}  // namespace relrad
