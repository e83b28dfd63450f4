// The apparent geometry (Weiskopf et al.'s polygon rendering): the patch mesh with every vertex
// moved to where a moving observer sees it, subdivided so that straight edges curve as seen.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "view/camera.hpp"
#include "view/renderer.hpp"
#include "view/scene_view.hpp"

namespace relrad {

/// Subdivision controls. A straight patch edge is seen curved (aberration); it is halved, and
/// its halves halved, only where a piece bends by more than max_edge_angle_deg as seen
/// (apparent_bend), at most max_level times, so its pieces are short only where it curves. A
/// patch's interior is split uniformly to the coarsest level at which all three of its edges
/// are split at least evenly, and its boundary cells fan to its edges' further points: patches
/// far away or seen straight stay whole. If the mesh would exceed about max_triangles,
/// max_level is lowered until it fits. The default bend, 0.02 degrees, is a quarter of a pixel
/// at 640x480 and a 40 degree field; 10 levels (pieces of 1/1024 of an edge) keep it on the
/// patches beside an observer at 0.9c.
struct ApparentMeshOptions {
  double max_edge_angle_deg = 0.02;
  int max_level = 10;
  long long max_triangles = 4'000'000;
};

/// How far the apparent image of the scene segment p-q (m) bends away from the straight
/// segment between its apparent ends, radians: the largest angle, over the points at 1/4, 1/2
/// and 3/4 of it, between the point's apparent direction and the plane through the observer
/// and the apparent ends (the plane a straight segment between them is seen in). pi if an end
/// is at the observer.
double apparent_bend(const ObserverFrame& frame, const Eigen::Vector3d& p, const Eigen::Vector3d& q);

/// The mesh in the observer's coordinates, m. Positions are relative to the observer at the
/// observation event. With a camera, axes are the camera's: x = right, y = up, z = -forward
/// (the OpenGL / ParaView convention: a camera at the origin looking down -z with up +y shows
/// the picture); without one, the axes of the pure boost from S.
/// Vertices on shared edges of patches of the same material are shared (patches of different
/// materials have their own copies, at the same places, since their colours differ). Where
/// neighbouring patches are split to different levels, the coarser one fans its boundary
/// triangles to the finer edge's points: no T-junctions, so the mesh has no cracks.
struct ApparentMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  /// Per vertex: the patch it was made from (the first, if shared), the scene-frame point (m),
  /// Doppler factor, observed XYZ (Y in cd m^-2) and absolute linear sRGB brought into gamut.
  std::vector<int> vertex_patch;
  std::vector<Eigen::Vector3d> scene_position_m;
  std::vector<double> doppler;
  std::vector<Eigen::Vector3d> xyz, linear_srgb;
  /// Per triangle: its patch and its patch's subdivision level (its edges may be finer).
  std::vector<int> triangle_patch, triangle_level;
  /// Whether positions are in the camera basis (see above) or the boost axes.
  bool camera_axes = false;
};

/// Build the apparent mesh for an observer at frame.origin() with velocity frame.beta().
/// shader: built for a speed >= |beta|; it gives each vertex the observed colour of the
/// reflected radiance reconstructed at it (the solution's vertex values interpolated
/// barycentrically in its patch) plus the patch's emission, with D of the direction from
/// which the observer sees it. camera: if given, its basis rotates the result (above).
ApparentMesh build_apparent_mesh(const SceneView& view, const Shader& shader,
                                 const ObserverFrame& frame, const Camera* camera,
                                 const ApparentMeshOptions& options = {});

}  // namespace relrad
