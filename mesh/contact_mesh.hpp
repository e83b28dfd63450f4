// Contact lines: where one surface rests on another (a block on the floor), the light changes
// from full to none across a line that no uniform mesh follows. Internal to mesh/.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mesh/tri_mesh.hpp"

namespace relrad {

/// A straight segment in the scene frame, m.
using Segment = std::array<Eigen::Vector3d, 2>;

/// The contact segments of surface `s` among the clean surfaces, each cut to its pieces on s
/// (within tolerance_m of one of s's triangles) and not along s's boundary: edges of other
/// surfaces that lie in s's plane (both ends within tolerance_m of it, or within
/// overlay_gap_m) next to a face of theirs that leaves the plane (more than 8 degrees from it:
/// a block side standing on the floor, not a rug lying on it); and the outlines, projected into
/// s's plane, of overlays: faces parallel to s (within 1 degree) lying between tolerance_m and
/// overlay_gap_m off its plane (a lamp panel hung just below the ceiling, a sheet pinned 1 mm
/// before a board), which hide what is under them, taken face by face whatever else their
/// surface holds. Empty when s is not planar (normals within 3e-5 rad and vertices within
/// tolerance_m of one plane).
std::vector<Segment> contact_segments(const std::vector<TriMesh>& clean, int s, double tolerance_m,
                                      double overlay_gap_m = 0.0);

/// A planar part of a surface with its contact segments (contact_segments against every
/// surface, its own surface's other parts included).
struct ContactPart {
  TriMesh mesh;
  std::vector<Segment> segments;
};

/// Where a surface has contact lines. A planar surface with contact segments is one part and
/// rest is empty. A surface of several planes (a material group of walls and window reveals, a
/// box) is split into its planes (faces whose normals agree within 3e-5 rad and whose planes
/// are within tolerance_m); each plane with contact segments is a part, and rest holds the
/// faces of the others. No parts: the surface has no contact lines.
struct SurfaceContacts {
  std::vector<ContactPart> parts;
  TriMesh rest;
};

/// The bounding box of each surface (m), what surface_contacts skips surfaces by.
std::vector<Eigen::AlignedBox3d> surface_bounds(const std::vector<TriMesh>& clean);

/// The contacts of clean surface s (see SurfaceContacts), tolerances as contact_segments;
/// bounds is surface_bounds(clean).
SurfaceContacts surface_contacts(const std::vector<TriMesh>& clean,
                                 std::span<const Eigen::AlignedBox3d> bounds, int s,
                                 double tolerance_m, double overlay_gap_m = 0.0);

/// Surface clean (planar) meshed by CGAL's 2D constrained Delaunay mesher with its boundary and
/// the segments as constraints: no triangle crosses a contact line. Triangles have no angle
/// below 20.7 degrees (CGAL's shape bound 0.125) and edges up to target_edge_m (m). nullopt when
/// clean is not planar, target_edge_m <= 0, or the mesh would exceed max_faces faces. Face
/// orientation is clean's.
std::optional<TriMesh> contact_mesh(const TriMesh& clean, const std::vector<Segment>& segments,
                                    double target_edge_m, long max_faces, bool graded = true);

}  // namespace relrad
