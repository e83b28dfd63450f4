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

#include <CGAL/Simple_cartesian.h>
#include <CGAL/squared_distance_3.h>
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
    m_emitter_radiance.push_back(m_binned.exitance(mesh.material(f)) / std::numbers::pi);
    m_emitted_w += power;
    m_emitter_cdf.push_back(m_emitted_w);
  }
  for (double& c : m_emitter_cdf) c /= m_emitted_w;
  if (!m_emitter_cdf.empty()) m_emitter_cdf.back() = 1.0;
  m_power_choice = m_emitter_cdf.empty() ? std::vector<double>{0.0} : m_emitter_cdf;
}

ReferenceTracer::~ReferenceTracer() = default;

namespace {

/// Solid angle (sr) of the triangle with unit corner directions a, b, c (Van Oosterom and
/// Strackee 1983: tan(omega / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a)).
double solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 2.0 * std::atan2(std::abs(a.dot(b.cross(c))), 1.0 + a.dot(b) + b.dot(c) + c.dot(a));
}

/// A direction distributed uniformly over the spherical triangle of unit vectors a, b, c
/// (Arvo 1995, "Stratified sampling of spherical triangles"), from u1, u2 in [0, 1).
Eigen::Vector3d spherical_triangle_direction(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                             const Eigen::Vector3d& c, double u1, double u2) {
  const Eigen::Vector3d nab = a.cross(b).normalized(), nbc = b.cross(c).normalized(),
                        nca = c.cross(a).normalized();
  const double alpha = std::acos(std::clamp(-nab.dot(nca), -1.0, 1.0));
  const double beta = std::acos(std::clamp(-nbc.dot(nab), -1.0, 1.0));
  const double gamma = std::acos(std::clamp(-nca.dot(nbc), -1.0, 1.0));
  const double area = u1 * (alpha + beta + gamma - std::numbers::pi);
  const double s = std::sin(area - alpha), t = std::cos(area - alpha);
  const double u = t - std::cos(alpha), v = s + std::sin(alpha) * a.dot(b);
  const double q = std::clamp(((v * t - u * s) * std::cos(alpha) - v) / ((v * s + u * t) * std::sin(alpha)), -1.0, 1.0);
  const Eigen::Vector3d c_hat = q * a + std::sqrt(1.0 - q * q) * (c - c.dot(a) * a).normalized();
  const double z = 1.0 - u2 * (1.0 - c_hat.dot(b));
  const Eigen::Vector3d w = c_hat - c_hat.dot(b) * b;
  const double wn = w.norm();
  return wn > 0.0 ? Eigen::Vector3d(z * b + std::sqrt(std::max(0.0, 1.0 - z * z)) * (w / wn)) : b;
}

/// Emitter triangles seen under less than this (sr) are sampled by area: their 1/d^2 is tame
/// there and Arvo's construction loses digits.
constexpr double min_arvo_solid_angle = 1e-4;
/// Up to this many emitter faces, each next event chooses its face by the face's solid angle x
/// radiance at the point; beyond, by power.
constexpr std::size_t max_adaptive_emitters = 256;

}  // namespace

// The cumulative choice of emitter faces for next events from origin (normal n): by the face's
// solid angle x bin-summed radiance seen from there (up to max_adaptive_emitters faces; by area x
// exitance beyond), 0 for faces that cannot light origin. The last entry is the total (0:
// nothing can).
std::vector<double> ReferenceTracer::emitter_choice(const Eigen::Vector3d& origin,
                                                    const Eigen::Vector3d& n) const {
  const PatchMesh& mesh = m_scene.mesh;
  const std::size_t count = m_emitters.size();
  const bool adaptive = count <= max_adaptive_emitters;
  std::vector<double> cdf(count, 0.0);
  double total = 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const int face = m_emitters[k];
    double weight = m_emitter_cdf[k] - (k == 0 ? 0.0 : m_emitter_cdf[k - 1]);
    if (adaptive) {
      const std::array<int, 3> tri = mesh.triangle(face);
      const Eigen::Vector3d a = mesh.point(tri[0]) - origin, b = mesh.point(tri[1]) - origin,
                            c = mesh.point(tri[2]) - origin;
      const bool faces = -mesh.normal(face).dot(a) > 0.0 &&
                         (n.dot(a) > 0.0 || n.dot(b) > 0.0 || n.dot(c) > 0.0);
      weight = faces && a.norm() > 0.0 && b.norm() > 0.0 && c.norm() > 0.0
                   ? solid_angle(a.normalized(), b.normalized(), c.normalized()) *
                         m_emitter_radiance[k]
                   : 0.0;
    }
    total += weight;
    cdf[k] = total;
  }
  return cdf;
}

// Next-event estimation at origin (normal n): an emitter face chosen with probability p_k from
// choice (emitter_choice), then a direction uniform in its solid angle (Arvo 1995; area
// sampling for faces seen under less than 1e-4 sr); adds t L_e cos / (p_k pdf) when the ray
// reaches the face's front. Unbiased for any p_k > 0 on the faces that contribute. Solid-angle
// sampling removes the 1/d^2 spikes of area sampling next to an emitter (a window's frame, a
// ceiling beside a lamp), which made a classroom reference's noise 64% of its norm; choosing
// the face by what it sends to the point (the sample points' own next events) keeps a lamp
// beside the point from being picked once in a hundred.
void ReferenceTracer::add_direct(PathState& s, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& n, double u0, double u1,
                                 const std::vector<double>& choice) const {
  if (m_emitters.empty() || !(choice.back() > 0.0)) return;
  const PatchMesh& mesh = m_scene.mesh;
  const std::size_t count = m_emitters.size();
  const double total = choice.back(), target = u0 * total;
  const std::size_t k = std::min<std::size_t>(
      std::upper_bound(choice.begin(), choice.end(), target) - choice.begin(), count - 1);
  const double lo = k == 0 ? 0.0 : choice[k - 1];
  const double p_k = (choice[k] - lo) / total;
  if (!(p_k > 0.0)) return;
  u0 = std::clamp((target - lo) / (choice[k] - lo), 0.0, 1.0 - 0x1.0p-53);  // reused inside the face
  const int face = m_emitters[k];
  const std::array<int, 3> tri = mesh.triangle(face);
  const Eigen::Vector3d a = mesh.point(tri[0]) - origin, b = mesh.point(tri[1]) - origin,
                        c = mesh.point(tri[2]) - origin;
  if (!(-mesh.normal(face).dot(a) > 0.0)) return;  // origin behind the face: no light
  const double omega = a.norm() > 0.0 && b.norm() > 0.0 && c.norm() > 0.0
                           ? solid_angle(a.normalized(), b.normalized(), c.normalized())
                           : 0.0;
  Eigen::Vector3d w;
  double inverse_pdf;  // of the direction, sr: x cos_x gives the solid-angle estimator
  double dist;
  if (omega >= min_arvo_solid_angle) {
    w = spherical_triangle_direction(a.normalized(), b.normalized(), c.normalized(), u0, u1);
    inverse_pdf = omega;
    const double along = -mesh.normal(face).dot(w);  // distance along w to the face's plane
    if (!(along > 0.0)) return;
    dist = -mesh.normal(face).dot(a) / along;
  } else {
    const double r = std::sqrt(u0);
    const Eigen::Vector3d d = (1.0 - r) * a + r * (1.0 - u1) * b + r * u1 * c;
    dist = d.norm();
    if (!(dist > 0.0)) return;
    w = d / dist;
    const double cos_y = -mesh.normal(face).dot(w);
    if (cos_y <= 0.0) return;
    inverse_pdf = mesh.area(face) * cos_y / (dist * dist);
  }
  if (dist <= 2.0 * m_epsilon) return;
  const double cos_x = n.dot(w);
  if (cos_x <= 0.0) return;  // below the point's plane
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  set_ray(ray, origin, w, dist - m_epsilon);
  rtcOccluded1(m_embree->scene, &context, &ray);
  if (ray.tfar < 0.0f) return;  // occluded (Embree sets tfar to -inf)
  const double g = cos_x * inverse_pdf / p_k;
  s.h += g * s.t * m_binned.radiance.row(mesh.material(face)).transpose();
}

double ReferenceTracer::lit_fraction(const SamplePoint& p, int per_side) const {
  const PatchMesh& mesh = m_scene.mesh;
  const Eigen::Vector3d origin = p.x + m_epsilon * p.n;
  double seen = 0.0, all = 0.0;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (std::size_t k = 0; k < m_emitters.size(); ++k) {
    const int face = m_emitters[k];
    const std::array<int, 3> tri = mesh.triangle(face);
    const Eigen::Vector3d a = mesh.point(tri[0]), e1 = mesh.point(tri[1]) - a,
                          e2 = mesh.point(tri[2]) - a, normal = mesh.normal(face);
    const double per_sample = m_emitter_radiance[k] * mesh.area(face) / (per_side * per_side);
    for (int i = 0; i < per_side; ++i)
      for (int j = 0; j < per_side; ++j) {
        const double r = std::sqrt((i + 0.5) / per_side), v = (j + 0.5) / per_side;
        Eigen::Vector3d w = a + r * (1.0 - v) * e1 + r * v * e2 - origin;
        const double dist = w.norm();
        if (!(dist > 2.0 * m_epsilon)) continue;
        w /= dist;
        const double cos_x = p.n.dot(w), cos_y = -normal.dot(w);
        if (cos_x <= 0.0 || cos_y <= 0.0) continue;
        const double g = per_sample * cos_x * cos_y / (dist * dist);
        all += g;
        RTCRay ray;
        set_ray(ray, origin, w, dist - m_epsilon);
        rtcOccluded1(m_embree->scene, &context, &ray);
        if (!(ray.tfar < 0.0f)) seen += g;
      }
  }
  return all > 0.0 ? seen / all : 0.0;
}

// One path from p: direct light at p, then cosine-weighted bounces. At a front-side hit y the
// throughput takes rho(y) and direct light at y is added; emission met by a bounce is not (the
// next-event estimate counts it). Russian roulette on the throughput after 3 bounces.
void ReferenceTracer::trace_path(PathState& s, const SamplePoint& p, double u0, double u1,
                                 double v0, double v1, std::uint64_t point, std::uint64_t sample,
                                 const TraceOptions& options,
                                 const std::vector<double>& point_choice) const {
  const PatchMesh& mesh = m_scene.mesh;
  s.t.setOnes();
  Eigen::Vector3d n = p.n, origin = p.x + m_epsilon * p.n;
  add_direct(s, origin, n, v0, v1, point_choice);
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
    add_direct(s, origin, n, next(0), next(1), m_power_choice);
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
  // The point's next events choose their emitter by what it sends there: computed once.
  const std::vector<double> point_choice =
      m_emitters.empty() ? std::vector<double>{0.0} : emitter_choice(p.x + m_epsilon * p.n, p.n);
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
      trace_path(s, p, u0, u1, v0, v1, point, sample, options, point_choice);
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

/// Distance (m) from x to the nearest face of a surface other than s; inf when there is none.
double distance_to_other_surfaces(const PatchMesh& mesh, int s, const Eigen::Vector3d& x,
                                  const std::vector<Eigen::AlignedBox3d>& boxes) {
  using K = CGAL::Simple_cartesian<double>;
  const K::Point_3 q(x.x(), x.y(), x.z());
  double best = std::numeric_limits<double>::infinity();  // squared
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (mesh.surface(f) == s || boxes[f].squaredExteriorDistance(x) >= best) continue;
    const std::array<int, 3> tri = mesh.triangle(f);
    auto point = [&](int c) {
      const Eigen::Vector3d y = mesh.point(tri[c]);
      return K::Point_3(y.x(), y.y(), y.z());
    };
    best = std::min(best, CGAL::squared_distance(q, K::Triangle_3(point(0), point(1), point(2))));
  }
  return std::sqrt(best);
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
  std::vector<Eigen::AlignedBox3d> boxes(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int c : mesh.triangle(f)) boxes[f].extend(mesh.point(c));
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
        p.clear_m = distance_to_other_surfaces(mesh, s, p.x, boxes);
        points.push_back(p);
      }
    }
  }
  return points;
}

}  // namespace relrad::reference
