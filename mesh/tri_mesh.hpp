// The triangle mesh type shared by meshing, the patch mesh and the mesh readers.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace relrad {

/// OpenMesh traits with double-precision points; lengths in m once a shape's transform is applied.
struct TriMeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};

/// One surface (or a whole scene) as an OpenMesh triangle mesh.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<TriMeshTraits>;

}  // namespace relrad
