// Vertex values from per-patch values, for display and interpolation.
#pragma once

#include <Eigen/Core>

namespace relrad {

class PatchMesh;

/// Correction steps of reconstruct_vertices. One: on the measured Cornell box the error of what
/// view shows falls from 0.0281 to 0.0222 at 500 patches + 2 rounds, 0.0429 to 0.0252 at 3k
/// uniform patches, 0.0089 to 0.0080 at 1000 + 4 rounds, the classroom's from 0.0978 to 0.0939
/// at 40k; two gain 0.001-0.002 more on the coarse settings and lose as much on the fine ones.
inline constexpr int reconstruction_corrections = 1;

/// vertices x columns: vertex values (any unit) for the barycentric interpolation of per-patch
/// values (patches x columns, each a face's mean). Start: the area-weighted average of the
/// faces around each vertex, which flattens every maximum and fills every minimum (the
/// Cornell green wall's directly lit peak read 9% low between 4-5 cm elements, where the
/// element means were 3% low). Then reconstruction_corrections steps give each vertex the
/// area-weighted mean of its faces' residuals (face mean minus the mean of its three vertex
/// values, which is the interpolant's mean over it), so the interpolant keeps the face means
/// better; each vertex is then held between the smallest and largest value of its faces, so
/// a step between faces (a shadow edge) makes no overshoot and values stay non-negative. A
/// linear field's exact vertex values are a fixed point. The patch mesh splits vertices at
/// sharp edges, so this never blurs across a crease. Vertices with no face get 0.
Eigen::MatrixXf reconstruct_vertices(const PatchMesh& mesh, const Eigen::MatrixXf& per_patch);

/// The same from per-corner values (row 3 f + i: face f's corner i, as corner_gather.hpp
/// gives them), whose mean over each face's three corners is its mean: each vertex starts from
/// the area-weighted average of its faces' corner values, the correction steps follow, and
/// the vertex is held between its corners' smallest and largest value.
Eigen::MatrixXf reconstruct_from_corners(
    const PatchMesh& mesh, const Eigen::MatrixXf& per_patch,
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& corner);

}  // namespace relrad
