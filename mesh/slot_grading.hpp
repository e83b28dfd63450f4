// The grading lines of slots an emitter lights (contact_mesh.hpp, grading_lines): where they
// come from, and which of them a mesh follows. Internal to mesh/; lengths in m.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "mesh/contact_mesh.hpp"
#include "mesh/plane_frame.hpp"

namespace relrad {

/// Overlay faces of one surface over a plane beyond which it gets no grading lines, and grading
/// lines per plane beyond which it keeps none: what they cost is quadratic (each mouth is probed
/// against the cover, each line checked against those kept). The classroom's planes have at
/// most 296 of those faces and 116 lines.
inline constexpr std::size_t max_cover_faces = 2048, max_grading_lines = 4096;

/// Appends to out the grading lines that the overlay faces (over) of clean[cover_surface]
/// (other) make on the plane of surface (its triangles in 2D), the plane being part of
/// clean[own_surface] (-1: none): see grading_lines.
void slot_grading(const TriMesh& surface, const PlaneFrame& plane, const Triangles2d& triangles,
                  const TriMesh& other, const std::vector<unsigned char>& over, const SurfaceIndex& index,
                  int cover_surface, int own_surface, double tolerance_m, std::vector<GradingLine>& out);

/// The grading lines contact_mesh follows: offsets up to half of target_m, finest first,
/// without those that run beside a line already kept (the boundary's, a contact's, a finer
/// grading line's: within 1 degree and a quarter of their offset, over a common stretch). Two
/// covers of one mouth, a 6 mm gap to the glass and a frame's 1 mm, made lines 0.4 um apart.
std::vector<GradingLine> kept_grading(std::span<const GradingLine> grading, const std::vector<Segment>& lines,
                                      const PlaneFrame& plane, double target_m);

}  // namespace relrad
