// Element subdivision below the input patches: conforming newest-vertex bisection.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "mesh/patch_mesh.hpp"

namespace relrad {

/// A refined mesh and, per new face, the face of the coarser mesh it lies in.
struct RefinedMesh {
  PatchMesh mesh;
  std::vector<int> parent;
};

/// Per face, the face across each edge (edge k runs from corner k to corner k + 1 of
/// PatchMesh::triangle), or -1 on a boundary. Faces meet only where they share vertices: not
/// across creases, where the patch mesh splits its vertices, nor across surfaces.
std::vector<std::array<int, 3>> edge_neighbours(const PatchMesh& mesh);

/// Split every marked face (marked[f] != 0) into four by two newest-vertex bisections (Mitchell
/// 1991; Stevenson 2008): each face bisects across its refinement edge, the edge opposite its
/// newest vertex (PatchMesh::newest), and its children take the new midpoint as their newest
/// vertex. Neighbours are bisected as far as needed to keep the mesh conforming (no hanging
/// vertices within a surface), so vertex values stay continuous where they were. Shapes stay
/// within a bounded set of similarity classes however often a face is refined. Every child
/// keeps its parent's material, surface and input patch (PatchMesh::patch). Surfaces keep their
/// contiguous vertex and face blocks, so the result writes and reads back like any patch mesh.
/// Deterministic: faces and vertices come out in an order fixed by the input alone.
RefinedMesh refine_marked(const PatchMesh& mesh, std::span<const unsigned char> marked);

/// Split every face levels[f] times (0: not at all): refine_marked repeated, each time on the
/// children of the faces that still have splits left; parent maps to the faces of `mesh`.
RefinedMesh refine_levels(const PatchMesh& mesh, std::span<const unsigned char> levels);

}  // namespace relrad
