// Built-in shapes for tests and examples. All produce triangle meshes in the shape's own frame;
// apply a Transform afterwards. Lengths in m.
#pragma once

#include <Eigen/Geometry>

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// Affine map from a shape's frame to the scene frame (lengths in m).
using Transform = Eigen::Affine3d;

/// Unit-free rectangle: corner + the two edge vectors u, v; normal is u x v (normalised).
TriMesh make_rectangle(const Eigen::Vector3d& corner, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v);
/// Axis-aligned box [min, max]; normals point out, or into the box when inward is true.
TriMesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, bool inward);
/// Sphere of radius around center, as a geodesic (subdivided icosahedron) mesh whose edges are
/// near target_edge_m; normals point out, or inward (for an enclosure) when inward is true.
TriMesh make_sphere(const Eigen::Vector3d& center, double radius, double target_edge_m,
                    bool inward);
/// Disk of radius around center with the given normal, as a polygon fan fine enough that its
/// boundary chord is near target_edge_m (area error of the polygon stated in the .cpp).
TriMesh make_disk(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                  double target_edge_m);

/// Apply a transform to every point of mesh (normals follow; a mirroring transform flips faces
/// so that normals keep their side).
void transform_mesh(TriMesh& mesh, const Transform& transform);

}  // namespace relrad
