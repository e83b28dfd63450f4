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

/// Per surface, its bounding box (m), what surface_contacts skips surfaces by, and whether it
/// emits (grading lines follow only the slots an emitter lights).
struct SurfaceIndex {
  std::vector<Eigen::AlignedBox3d> bounds;
  std::vector<unsigned char> emits;
};

/// The index of the clean surfaces; emits (one per surface, or empty: none emits).
SurfaceIndex surface_index(const std::vector<TriMesh>& clean, std::vector<unsigned char> emits = {});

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

/// A line along which light falls off into a narrow gap, offset_m (m) inside its mouth: not a
/// discontinuity, so the mesh follows it and the vertices along it stay shared.
struct GradingLine {
  Segment line;
  double offset_m;
};

/// The grading lines of the planar surface among the clean surfaces, skipping clean[skip]. Where
/// an overlay (as contact_segments has it) lies gap_m off the plane, light enters the slot
/// between them through its mouths (the overlay's outline on the plane, and the plane's own
/// boundary where the overlay covers it). Next to an emitter (another surface's box within 8
/// gap_m of the mouth) it falls off over a few gap widths from a bright mouth: lines parallel
/// to each such mouth at gap_m x 1/2, 1, 2, ..., 32 inside it, cut to where they lie on the
/// plane and under the overlay (the classroom's window frames 1 mm off the reveals, lit only
/// within a few mm of the glass). Empty when the plane has no such slot.
std::vector<GradingLine> grading_lines(const TriMesh& surface, const std::vector<TriMesh>& clean,
                                       const SurfaceIndex& index, int skip, double tolerance_m,
                                       double overlay_gap_m);

/// A planar part of a surface with its contact segments (contact_segments against every
/// surface, its own surface's other parts included) and its grading lines.
struct ContactPart {
  TriMesh mesh;
  std::vector<Segment> segments;
  std::vector<GradingLine> grading;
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

/// The contacts and grading lines of clean surface s (see SurfaceContacts), tolerances as
/// contact_segments; index is surface_index(clean, ...).
SurfaceContacts surface_contacts(const std::vector<TriMesh>& clean, const SurfaceIndex& index, int s,
                                 double tolerance_m, double overlay_gap_m = 0.0);

/// Surface clean (planar) meshed by CGAL's 2D constrained Delaunay mesher with its boundary and
/// the segments as constraints: no triangle crosses a contact line. Triangles have no angle
/// below 20.7 degrees (CGAL's shape bound 0.125) and edges up to target_edge_m (m). nullopt when
/// clean is not planar, target_edge_m <= 0, or the mesh would exceed max_faces faces. Face
/// orientation is clean's.
///
/// Grading lines offset up to half of target_edge_m are followed too, without splitting the
/// vertices along them (coarser ones are where the elements are that size anyway).
std::optional<TriMesh> contact_mesh(const TriMesh& clean, const std::vector<Segment>& segments,
                                    double target_edge_m, long max_faces, bool graded = true,
                                    std::span<const GradingLine> grading = {});

}  // namespace relrad
