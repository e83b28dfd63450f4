#include "mesh/ray_engine.hpp"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "mesh/geometric_range.hpp"
#include "mesh/patch_mesh.hpp"

namespace relrad {

namespace {

/// Embree reports errors through this callback (from inside the failing API call).
void throw_embree_error(void* /*user*/, RTCError code, const char* message) {
  throw std::runtime_error("Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                           (message ? message : "(no message)"));
}

/// Embree's traversal assumes denormals are flushed (its docs ask every calling thread to set
/// FTZ/DAZ for speed); done once per thread that queries.
void set_flush_to_zero() {
  thread_local const bool done = [] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    return true;
  }();
  (void)done;
}

/// The intersect context handed to the filter callback. Embree passes &context back, so it
/// must be the first member; rays[RTCRay::id] is the query, for single rays and packets alike.
struct IgnoreContext {
  RTCIntersectContext context;
  const Ray* rays = nullptr;
};

/// Context filter: rejects candidate hits on a ray's ignore0/ignore1 faces (intersect and
/// occluded queries).
void ignore_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const IgnoreContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const Ray& ray = ctx->rays[RTCRayN_id(args->ray, args->N, i)];
    const int face = static_cast<int>(RTCHitN_primID(args->hit, args->N, i));
    if (face == ray.ignore0 || face == ray.ignore1) args->valid[i] = 0;
  }
}

/// The filter runs only for queries that ignore some face: a filter callback costs up to a
/// factor 2 in throughput (packets fall back to narrower traversal), so others skip it.
IgnoreContext make_context(std::span<const Ray> rays) {
  IgnoreContext ctx;
  rtcInitIntersectContext(&ctx.context);
  ctx.rays = rays.data();
  for (const Ray& ray : rays)
    if (ray.ignore0 >= 0 || ray.ignore1 >= 0) {
      ctx.context.filter = ignore_filter;
      break;
    }
  return ctx;
}

/// The last guard before Embree, which asserts on origins beyond float range (issue 13): every
/// ray's origin within the geometric range, its direction finite and non-zero. A few compares
/// per ray (no measurable cost in bench_rays); callers check with the file and place first.
void check_ray(const Ray& ray) {
  constexpr float limit = static_cast<float>(GeometricRange::max_coordinate_m);
  const bool origin_ok = std::abs(ray.origin.x()) <= limit && std::abs(ray.origin.y()) <= limit &&
                         std::abs(ray.origin.z()) <= limit;  // false for NaN
  const float length = ray.direction.squaredNorm();
  if (!origin_ok || !(length > 0.0f) || !std::isfinite(length) || std::isnan(ray.t_near) ||
      std::isnan(ray.t_far))
    throw std::invalid_argument("RayEngine: a ray outside the geometric range (origin within +-" +
                                std::to_string(GeometricRange::max_coordinate_m) +
                                " m, direction finite and non-zero)");
}

void fill_ray(RTCRay& r, const Ray& ray, unsigned id) {
  check_ray(ray);
  r.org_x = ray.origin.x();
  r.org_y = ray.origin.y();
  r.org_z = ray.origin.z();
  r.dir_x = ray.direction.x();
  r.dir_y = ray.direction.y();
  r.dir_z = ray.direction.z();
  r.tnear = ray.t_near;
  r.tfar = ray.t_far;
  r.time = 0.0f;
  r.mask = 0xFFFFFFFFu;
  r.id = id;
  r.flags = 0;
}

/// Lane of a 16-wide packet; lanes past count are inactive but hold a valid empty ray.
void fill_lane(RTCRay16& r, int lane, const Ray& ray, unsigned id) {
  check_ray(ray);
  r.org_x[lane] = ray.origin.x();
  r.org_y[lane] = ray.origin.y();
  r.org_z[lane] = ray.origin.z();
  r.dir_x[lane] = ray.direction.x();
  r.dir_y[lane] = ray.direction.y();
  r.dir_z[lane] = ray.direction.z();
  r.tnear[lane] = ray.t_near;
  r.tfar[lane] = ray.t_far;
  r.time[lane] = 0.0f;
  r.mask[lane] = 0xFFFFFFFFu;
  r.id[lane] = id;
  r.flags[lane] = 0;
}

constexpr int packet = 16;

/// Fill a packet with rays[start, start + 16) and its valid mask (-1 active, 0 inactive).
void fill_packet(RTCRay16& r, int* valid, std::span<const Ray> rays, std::size_t start) {
  const Ray empty;
  for (int lane = 0; lane < packet; ++lane) {
    const std::size_t index = start + lane;
    const bool active = index < rays.size();
    valid[lane] = active ? -1 : 0;
    fill_lane(r, lane, active ? rays[index] : empty, active ? static_cast<unsigned>(index) : 0u);
  }
}

}  // namespace

struct RayEngine::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

RayEngine::RayEngine(const PatchMesh& mesh, RayPrecision precision)
    : m_impl(std::make_unique<Impl>()) {
  for (int v = 0; v < mesh.vertex_count(); ++v)
    if (const std::string why = point_range_problem(mesh.point(v)); !why.empty())
      throw std::invalid_argument("RayEngine: vertex " + std::to_string(v) + ": " + why);
  m_impl->device = rtcNewDevice(nullptr);
  if (!m_impl->device)
    throw std::runtime_error("Embree: cannot create device (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(m_impl->device, throw_embree_error, nullptr);
  m_impl->scene = rtcNewScene(m_impl->device);
  rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
  int flags = RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
  if (precision == RayPrecision::Watertight) flags |= RTC_SCENE_FLAG_ROBUST;
  rtcSetSceneFlags(m_impl->scene, static_cast<RTCSceneFlags>(flags));
  if (mesh.face_count() > 0) {
    RTCGeometry geometry = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertex_count()));
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      const Eigen::Vector3d p = mesh.point(v);
      for (int k = 0; k < 3; ++k) vertices[3 * v + k] = static_cast<float>(p[k]);
    }
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.face_count()));
    for (int f = 0; f < mesh.face_count(); ++f)
      for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(mesh.triangle(f)[k]);
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(m_impl->scene, geometry, 0);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(m_impl->scene);
}

RayEngine::~RayEngine() {
  if (m_impl->scene) rtcReleaseScene(m_impl->scene);
  if (m_impl->device) rtcReleaseDevice(m_impl->device);
}

Hit RayEngine::closest_hit(const Ray& ray) const {
  set_flush_to_zero();
  IgnoreContext ctx = make_context({&ray, 1});
  RTCRayHit rh;
  fill_ray(rh.ray, ray, 0);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_impl->scene, &ctx.context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return {static_cast<int>(rh.hit.primID), rh.ray.tfar, rh.hit.u, rh.hit.v};
}

bool RayEngine::occluded(const Ray& ray) const {
  set_flush_to_zero();
  IgnoreContext ctx = make_context({&ray, 1});
  RTCRay r;
  fill_ray(r, ray, 0);
  rtcOccluded1(m_impl->scene, &ctx.context, &r);
  // Embree marks an occluded ray by setting tfar to -infinity.
  return r.tfar < 0.0f;
}

void RayEngine::closest_hit(std::span<const Ray> rays, std::span<Hit> hits) const {
  if (hits.size() != rays.size())
    throw std::invalid_argument("RayEngine::closest_hit: hits.size() != rays.size()");
  set_flush_to_zero();
  IgnoreContext ctx = make_context(rays);
  for (std::size_t start = 0; start < rays.size(); start += packet) {
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[packet];
    fill_packet(rh.ray, valid, rays, start);
    for (int lane = 0; lane < packet; ++lane) {
      rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, m_impl->scene, &ctx.context, &rh);
    for (int lane = 0; lane < packet && start + lane < rays.size(); ++lane) {
      Hit& hit = hits[start + lane];
      if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
        hit = Hit{};
        continue;
      }
      hit = {static_cast<int>(rh.hit.primID[lane]), rh.ray.tfar[lane], rh.hit.u[lane],
             rh.hit.v[lane]};
    }
  }
}

void RayEngine::occluded(std::span<const Ray> rays, std::span<unsigned char> occluded) const {
  if (occluded.size() != rays.size())
    throw std::invalid_argument("RayEngine::occluded: occluded.size() != rays.size()");
  set_flush_to_zero();
  IgnoreContext ctx = make_context(rays);
  for (std::size_t start = 0; start < rays.size(); start += packet) {
    alignas(64) RTCRay16 r;
    alignas(64) int valid[packet];
    fill_packet(r, valid, rays, start);
    rtcOccluded16(valid, m_impl->scene, &ctx.context, &r);
    for (int lane = 0; lane < packet && start + lane < rays.size(); ++lane)
      occluded[start + lane] = r.tfar[lane] < 0.0f ? 1 : 0;
  }
}

}  // namespace relrad
