// make_reference's points (stratified on the input triangles) and its path tracer (raw Embree 3,
// next-event estimation, Russian roulette).
#include "tests/bench/reference_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <embree3/rtcore.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

namespace relrad::reference {

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Orthonormal tangents of unit n (Duff et al., JCGT 6(1), 2017).
void tangents(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const double sign = std::copysign(1.0, n.z()), a = -1.0 / (sign + n.z()), b = n.x() * n.y() * a;
  t1 = {1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x()};
  t2 = {b, sign + n.y() * n.y() * a, -n.y()};
}

/// Cosine-weighted direction about n from (u0, u1) (Malley: a uniform disk point lifted).
Eigen::Vector3d cosine_direction(const Eigen::Vector3d& n, double u0, double u1) {
  Eigen::Vector3d t1, t2;
  tangents(n, t1, t2);
  const double r = std::sqrt(u0), phi = 2.0 * std::numbers::pi * u1;
  return (r * std::cos(phi)) * t1 + (r * std::sin(phi)) * t2 + std::sqrt(std::max(0.0, 1.0 - u0)) * n;
}

void set_ray(RTCRay& ray, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_far) {
  ray.org_x = static_cast<float>(origin.x());
  ray.org_y = static_cast<float>(origin.y());
  ray.org_z = static_cast<float>(origin.z());
  ray.dir_x = static_cast<float>(dir.x());
  ray.dir_y = static_cast<float>(dir.y());
  ray.dir_z = static_cast<float>(dir.z());
  ray.tnear = 0.0f;
  ray.tfar = static_cast<float>(t_far);
  ray.time = 0.0f;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
}

/// Denormals cost Embree time and change nothing here; set on every thread that traces.
void flush_denormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

void embree_error(void*, RTCError code, const char* message) {
  throw std::runtime_error("Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                           (message ? message : ""));
}

}  // namespace

double uniform(std::uint64_t seed, std::uint64_t point, std::uint64_t sample, std::uint64_t dim) {
  std::uint64_t x = splitmix64(seed);
  x = splitmix64(x ^ point);
  x = splitmix64(x ^ sample);
  x = splitmix64(x ^ dim);
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

double BinnedMaterials::exitance(int material) const {
  return std::numbers::pi * (radiance.row(material).transpose() * width_nm).sum();
}

BinnedMaterials bin_materials(const Scene& scene) {
  const WavelengthGrid& g = scene.grid;
  const int bins = g.bins(), count = static_cast<int>(scene.materials.size());
  BinnedMaterials b;
  b.rho = Eigen::ArrayXXd::Zero(count, bins);
  b.radiance = Eigen::ArrayXXd::Zero(count, bins);
  b.width_nm.resize(bins);
  for (int k = 0; k < bins; ++k) b.width_nm[k] = g.width_nm(k);
  for (int m = 0; m < count; ++m)
    for (int k = 0; k < bins; ++k) {
      const Material& mat = scene.materials[m];
      b.rho(m, k) = std::clamp(mat.reflectance.average(g.lower_nm(k), g.upper_nm(k)), 0.0, 1.0);
      if (mat.emission) b.radiance(m, k) = mat.emission->average(g.lower_nm(k), g.upper_nm(k));
    }
  return b;
}

struct ReferenceTracer::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

/// Per path: this batch's irradiance sum (per bin), the throughput and a scratch bin array.
struct ReferenceTracer::PathState {
  Eigen::ArrayXd h, t;
};

ReferenceTracer::ReferenceTracer(const Scene& scene)
    : m_scene(scene), m_binned(bin_materials(scene)), m_embree(std::make_unique<Embree>()) {
  const PatchMesh& mesh = scene.mesh;
  const int n = mesh.face_count();
  Eigen::AlignedBox3d box;
  for (int v = 0; v < mesh.vertex_count(); ++v) box.extend(mesh.point(v));
  m_epsilon = 2e-6 * std::max(box.diagonal().norm(), 1e-3);
  m_embree->device = rtcNewDevice(nullptr);
  if (!m_embree->device) throw std::runtime_error("rtcNewDevice failed");
  rtcSetDeviceErrorFunction(m_embree->device, embree_error, nullptr);
  m_embree->scene = rtcNewScene(m_embree->device);
  rtcSetSceneFlags(m_embree->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m_embree->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(m_embree->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Three vertices of its own per face: primID is the face index.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  for (int f = 0; f < n; ++f) {
    const std::array<int, 3> tri = mesh.triangle(f);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p = mesh.point(tri[c]);
      for (int a = 0; a < 3; ++a) vertices[9 * f + 3 * c + a] = static_cast<float>(p[a]);
      indices[3 * f + c] = static_cast<unsigned>(3 * f + c);
    }
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(m_embree->scene, geometry, 0);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(m_embree->scene);
  for (int f = 0; f < n; ++f) {
    const double power = mesh.area(f) * m_binned.exitance(mesh.material(f));
    if (power <= 0) continue;
    m_emitters.push_back(f);
    m_emitted_w += power;
    m_emitter_cdf.push_back(m_emitted_w);
  }
  for (double& c : m_emitter_cdf) c /= m_emitted_w;
  if (!m_emitter_cdf.empty()) m_emitter_cdf.back() = 1.0;
}

ReferenceTracer::~ReferenceTracer() = default;

// Next-event estimation at origin (normal n): one point on an emitter face, chosen with
// probability density (area x exitance) / emitted power; adds t L_e cos cos' / d^2 / pdf.
void ReferenceTracer::add_direct(PathState& s, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& n, double u0, double u1) const {
  if (m_emitters.empty()) return;
  const auto it = std::lower_bound(m_emitter_cdf.begin(), m_emitter_cdf.end(), u0);
  const std::size_t k = std::min<std::size_t>(it - m_emitter_cdf.begin(), m_emitters.size() - 1);
  const double lo = k == 0 ? 0.0 : m_emitter_cdf[k - 1];
  u0 = std::clamp((u0 - lo) / (m_emitter_cdf[k] - lo), 0.0, 1.0);  // reused inside the face
  const PatchMesh& mesh = m_scene.mesh;
  const int face = m_emitters[k];
  const std::array<int, 3> tri = mesh.triangle(face);
  const double r = std::sqrt(u0);
  const Eigen::Vector3d y = (1.0 - r) * mesh.point(tri[0]) + r * (1.0 - u1) * mesh.point(tri[1]) +
                            r * u1 * mesh.point(tri[2]);
  const Eigen::Vector3d d = y - origin;
  const double dist = d.norm();
  if (dist <= 2.0 * m_epsilon) return;
  const Eigen::Vector3d w = d / dist;
  const double cos_x = n.dot(w), cos_y = -mesh.normal(face).dot(w);
  if (cos_x <= 0.0 || cos_y <= 0.0) return;  // behind the point, or the light's back side
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  set_ray(ray, origin, w, dist - m_epsilon);
  rtcOccluded1(m_embree->scene, &context, &ray);
  if (ray.tfar < 0.0f) return;  // occluded (Embree sets tfar to -inf)
  const int material = mesh.material(face);
  const double g = cos_x * cos_y / (dist * dist) * m_emitted_w / m_binned.exitance(material);
  s.h += g * s.t * m_binned.radiance.row(material).transpose();
}

// One path from p: direct light at p, then cosine-weighted bounces. At a front-side hit y the
// throughput takes rho(y) and direct light at y is added; emission met by a bounce is not (the
// next-event estimate counts it). Russian roulette on the throughput after 3 bounces.
void ReferenceTracer::trace_path(PathState& s, const SamplePoint& p, double u0, double u1,
                                 double v0, double v1, std::uint64_t point, std::uint64_t sample,
                                 const TraceOptions& options) const {
  const PatchMesh& mesh = m_scene.mesh;
  s.t.setOnes();
  Eigen::Vector3d n = p.n, origin = p.x + m_epsilon * p.n;
  add_direct(s, origin, n, v0, v1);
  Eigen::Vector3d dir = cosine_direction(n, u0, u1);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (int bounce = 1; bounce <= options.max_bounces; ++bounce) {
    RTCRayHit rh;
    set_ray(rh.ray, origin, dir, std::numeric_limits<float>::infinity());
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_embree->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;  // escaped: nothing comes back
    const int face = static_cast<int>(rh.hit.primID);
    n = mesh.normal(face);
    if (n.dot(dir) >= 0.0) return;  // back side: black
    s.t *= m_binned.rho.row(mesh.material(face)).transpose();
    const double t_max = s.t.maxCoeff();
    if (t_max <= 0.0) return;
    const std::array<int, 3> tri = mesh.triangle(face);
    const double a = rh.hit.u, b = rh.hit.v;  // Embree: weights of vertices 1 and 2
    origin = (1.0 - a - b) * mesh.point(tri[0]) + a * mesh.point(tri[1]) + b * mesh.point(tri[2]) +
             m_epsilon * n;
    const std::uint64_t dim = 4 + 5 * static_cast<std::uint64_t>(bounce - 1);
    const auto next = [&](std::uint64_t k) { return uniform(options.seed, point, sample, dim + k); };
    add_direct(s, origin, n, next(0), next(1));
    if (bounce >= 3) {
      const double q = std::min(0.95, t_max);
      if (next(2) >= q) return;
      s.t /= q;
    }
    dir = cosine_direction(n, next(3), next(4));
  }
}

// Batches of n paths each; within a batch the first m^2 paths (m = floor(sqrt n)) are jittered
// over an m x m grid of the first direction and, transposed, of the direct-light sample.
PointEstimate ReferenceTracer::estimate(const SamplePoint& p, std::uint64_t point,
                                        const TraceOptions& options) const {
  flush_denormals();
  const int bins = static_cast<int>(m_binned.width_nm.size()), batches = options.batches;
  const int n = (options.paths + batches - 1) / batches;
  const int m = static_cast<int>(std::floor(std::sqrt(static_cast<double>(n))));
  const Eigen::ArrayXd weight = m_binned.width_nm * m_binned.rho.row(m_scene.mesh.material(p.face)).transpose();
  PathState s{Eigen::ArrayXd(bins), Eigen::ArrayXd(bins)};
  PointEstimate e;
  e.irradiance = Eigen::ArrayXd::Zero(bins);
  std::vector<double> batch_r(batches);
  for (int k = 0; k < batches; ++k) {
    s.h.setZero();
    for (int j = 0; j < n; ++j) {
      const std::uint64_t sample = static_cast<std::uint64_t>(k) * n + j;
      const auto u = [&](std::uint64_t dim) { return uniform(options.seed, point, sample, dim); };
      double u0 = u(0), u1 = u(1), v0 = u(2), v1 = u(3);
      if (j < m * m) {
        const int cx = j % m, cy = j / m;
        u0 = (cx + u0) / m, u1 = (cy + u1) / m, v0 = (cy + v0) / m, v1 = (cx + v1) / m;
      }
      trace_path(s, p, u0, u1, v0, v1, point, sample, options);
    }
    e.irradiance += s.h;
    batch_r[k] = (weight * s.h).sum() / n;
  }
  e.irradiance /= static_cast<double>(n) * batches;
  double mean = 0, var = 0;
  for (double r : batch_r) mean += r / batches;
  for (double r : batch_r) var += (r - mean) * (r - mean);
  e.reflected_w_m2 = mean;
  e.standard_error = batches > 1 ? std::sqrt(var / (batches * (batches - 1.0))) : 0.0;
  return e;
}

namespace {

using Segment = std::array<Eigen::Vector3d, 2>;

/// Edges of surface s's faces that only one of its faces has, matched by vertex position (the
/// patch mesh splits vertices along creases, so indices would not match).
std::vector<Segment> boundary_edges(const PatchMesh& mesh, int s) {
  std::map<std::array<double, 6>, int> count;
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (mesh.surface(f) != s) continue;
    const std::array<int, 3> tri = mesh.triangle(f);
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d a = mesh.point(tri[c]), b = mesh.point(tri[(c + 1) % 3]);
      if (std::lexicographical_compare(b.data(), b.data() + 3, a.data(), a.data() + 3)) std::swap(a, b);
      ++count[{a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}];
    }
  }
  std::vector<Segment> edges;
  for (const auto& [k, c] : count)
    if (c == 1) edges.push_back({Eigen::Vector3d(k[0], k[1], k[2]), Eigen::Vector3d(k[3], k[4], k[5])});
  return edges;
}

double distance_to_edges(const Eigen::Vector3d& x, const std::vector<Segment>& edges) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& e : edges) {
    const Eigen::Vector3d d = e[1] - e[0];
    const double t = std::clamp((x - e[0]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (e[0] + t * d - x).norm());
  }
  return best;
}

/// Corners (barycentric along vertices 1 and 2, times k) of sub-triangle `index` of a k x k
/// split: the upright ones (i, j), (i+1, j), (i, j+1) first, then the inverted ones.
std::array<Eigen::Vector2d, 3> sub_triangle(int k, int index) {
  const bool upright = index < k * (k + 1) / 2;
  int rest = upright ? index : index - k * (k + 1) / 2, i = 0;
  for (int row = upright ? k : k - 1; rest >= row; --row) rest -= row, ++i;
  const double a = i, b = rest;
  if (upright) return {Eigen::Vector2d(a, b), Eigen::Vector2d(a + 1, b), Eigen::Vector2d(a, b + 1)};
  return {Eigen::Vector2d(a + 1, b), Eigen::Vector2d(a, b + 1), Eigen::Vector2d(a + 1, b + 1)};
}

}  // namespace

std::vector<SamplePoint> sample_points(const Scene& scene, const BinnedMaterials& binned,
                                       int min_points, std::uint64_t seed, bool include_emitters) {
  const PatchMesh& mesh = scene.mesh;
  const int surfaces = static_cast<int>(mesh.surface_names().size());
  const auto chosen = [&](int f) {
    return include_emitters || binned.exitance(mesh.material(f)) <= 0.0;
  };
  std::vector<double> area(surfaces, 0.0);
  double total = 0;
  for (int f = 0; f < mesh.face_count(); ++f)
    if (chosen(f)) area[mesh.surface(f)] += mesh.area(f), total += mesh.area(f);
  std::vector<SamplePoint> points;
  constexpr double shrink = 0.98;  // of each stratum about its centroid: no point on an edge
  for (int s = 0; s < surfaces; ++s) {
    if (area[s] <= 0) continue;
    const double wanted = std::max(16.0, std::ceil(min_points * area[s] / total));
    const std::vector<Segment> edges = boundary_edges(mesh, s);
    for (int f = 0; f < mesh.face_count(); ++f) {
      if (mesh.surface(f) != s || !chosen(f) || mesh.area(f) <= 0) continue;
      const int k = std::max(1, static_cast<int>(std::ceil(std::sqrt(wanted * mesh.area(f) / area[s]))));
      const std::array<int, 3> tri = mesh.triangle(f);
      const Eigen::Vector3d p0 = mesh.point(tri[0]), e1 = mesh.point(tri[1]) - p0,
                            e2 = mesh.point(tri[2]) - p0;
      for (int index = 0; index < k * k; ++index) {
        const std::array<Eigen::Vector2d, 3> c = sub_triangle(k, index);
        const auto u = [&](int dim) { return uniform(seed, (1ULL << 62) | f, index, dim); };
        const double r = std::sqrt(u(0)), v = u(1);
        const Eigen::Vector2d centre = (c[0] + c[1] + c[2]) / 3.0;
        const Eigen::Vector2d q = (1 - r) * c[0] + r * (1 - v) * c[1] + r * v * c[2];
        const Eigen::Vector2d bary = (centre + shrink * (q - centre)) / k;
        SamplePoint p;
        p.face = f, p.surface = s, p.n = mesh.normal(f);
        p.x = p0 + bary.x() * e1 + bary.y() * e2;
        p.weight_m2 = mesh.area(f) / (k * k);
        p.edge_m = distance_to_edges(p.x, edges);
        points.push_back(p);
      }
    }
  }
  return points;
}

}  // namespace relrad::reference
