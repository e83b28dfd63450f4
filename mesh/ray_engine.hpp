// Ray queries against the patch mesh through Embree 3.
#pragma once

#include <limits>
#include <memory>
#include <span>

#include <Eigen/Core>

namespace relrad {

class PatchMesh;

/// A ray or segment in the scene frame (m). Hits with t in (t_near, t_far) count. Faces
/// ignore0 and ignore1 (patch indices, -1 for none) are never hit: for segments between two
/// patches, whose end points lie on coplanar neighbours.
struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();
  float t_near = 0.0f;
  float t_far = std::numeric_limits<float>::infinity();
  int ignore0 = -1;
  int ignore1 = -1;
};

/// Closest hit: face = -1 when the ray escapes. (u, v) are the barycentric coordinates of the
/// hit relative to the face's second and third vertices; t in units of |direction| (m if unit).
struct Hit {
  int face = -1;
  float t = 0.0f;
  float u = 0.0f;
  float v = 0.0f;
};

/// Watertight: Embree's robust mode (RTC_SCENE_FLAG_ROBUST: conservative traversal and a
/// watertight triangle test), so a ray through an edge shared by two triangles hits one of
/// them. Fast: Embree's default, which lets rays within ~1e-7 of a shared edge through both
/// (issue 13); kept only to measure what watertightness costs (tests/bench/bench_rays).
enum class RayPrecision { Watertight, Fast };

/// An Embree BVH over a PatchMesh. Queries are const and thread-safe; batched queries use
/// Embree's packet/stream interface. The PatchMesh must outlive the engine. The mesh's vertices
/// and every ray's origin and direction must be inside the geometric range
/// (mesh/geometric_range.hpp; std::invalid_argument otherwise): Embree aborts on values beyond
/// float range.
class RayEngine {
 public:
  explicit RayEngine(const PatchMesh& mesh, RayPrecision precision = RayPrecision::Watertight);
  ~RayEngine();
  RayEngine(const RayEngine&) = delete;
  RayEngine& operator=(const RayEngine&) = delete;

  Hit closest_hit(const Ray& ray) const;
  bool occluded(const Ray& ray) const;
  /// Batched forms: hits.size() / occluded.size() == rays.size(). occluded entries are 0 or 1.
  void closest_hit(std::span<const Ray> rays, std::span<Hit> hits) const;
  void occluded(std::span<const Ray> rays, std::span<unsigned char> occluded) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace relrad
