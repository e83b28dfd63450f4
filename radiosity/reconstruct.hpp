// Vertex values from per-patch values, for display and interpolation.
#pragma once

#include <Eigen/Core>

namespace relrad {

class PatchMesh;

/// vertices x columns: the area-weighted average of the values (patches x columns, any unit) of
/// the faces around each vertex. The patch mesh splits vertices at sharp edges, so this never
/// blurs across a crease. Vertices with no face get 0.
Eigen::MatrixXf reconstruct_vertices(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch);

}  // namespace relrad
