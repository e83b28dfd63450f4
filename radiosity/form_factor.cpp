#include "radiosity/form_factor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/angle.hpp"

namespace relrad {

namespace {

std::array<Eigen::Vector3d, 3> corners(const PatchMesh& mesh, int face) {
  const auto t = mesh.triangle(face);
  return {mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2])};
}

// Largest distance from the centroid to a corner, m: the patch's size for quadrature choices.
double patch_radius(const PatchMesh& mesh, int face) {
  const auto v = corners(mesh, face);
  const Eigen::Vector3d& c = mesh.centroid(face);
  return std::max({(v[0] - c).norm(), (v[1] - c).norm(), (v[2] - c).norm()});
}

}  // namespace

Eigen::Vector3d sample_triangle(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                const Eigen::Vector3d& v2, double u1, double u2) {
  const double s = std::sqrt(u1);
  return (1.0 - s) * v0 + s * (1.0 - u2) * v1 + s * u2 * v2;
}

Eigen::Vector3d sample_triangle_stratum(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                        const Eigen::Vector3d& v2, int k, double u1, double u2) {
  const Eigen::Vector3d m01 = 0.5 * (v0 + v1), m12 = 0.5 * (v1 + v2), m20 = 0.5 * (v2 + v0);
  switch (k & 3) {
    case 0: return sample_triangle(v0, m01, m20, u1, u2);
    case 1: return sample_triangle(m01, v1, m12, u1, u2);
    case 2: return sample_triangle(m20, m12, v2, u1, u2);
    default: return sample_triangle(m01, m12, m20, u1, u2);
  }
}

double point_triangle_form_factor(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                  const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                  const Eigen::Vector3d& v2) {
  // One-sided source: p must lie in front of the triangle's plane.
  const Eigen::Vector3d ns = (v1 - v0).cross(v2 - v0);
  if (ns.dot(p - v0) <= 0.0) return 0.0;
  // Clip to the half-space in front of p (Sutherland-Hodgman against one plane): at most 4
  // corners remain, all relative to p.
  const std::array<Eigen::Vector3d, 3> in{v0 - p, v1 - p, v2 - p};
  std::array<Eigen::Vector3d, 4> poly;
  int count = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& a = in[k];
    const Eigen::Vector3d& b = in[(k + 1) % 3];
    const double da = n.dot(a), db = n.dot(b);
    if (da > 0.0) poly[count++] = a;
    if ((da > 0.0) != (db > 0.0)) poly[count++] = a + (da / (da - db)) * (b - a);
  }
  if (count < 3) return 0.0;
  // Lambert: F = -1/(2 pi) sum_k gamma_k n . unit(a_k x a_k+1), for corners counter-clockwise
  // about the source normal (the sign that makes a facing triangle positive).
  double sum = 0.0;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d& a = poly[k];
    const Eigen::Vector3d& b = poly[(k + 1) % count];
    const Eigen::Vector3d c = a.cross(b);
    const double cn = c.norm();
    if (cn <= 0.0) continue;
    const double gamma = angle_atan2(cn, a.dot(b));
    sum += gamma * n.dot(c) / cn;
  }
  return std::max(0.0, -sum / (2.0 * std::numbers::pi));
}

int form_factor_quadrature_level(const PatchMesh& mesh, int i, int j) {
  const double d = (mesh.centroid(i) - mesh.centroid(j)).norm();
  const double ratio = d / (patch_radius(mesh, i) + patch_radius(mesh, j));
  // Thresholds keep the quadrature error of the 1/r^2 integrand near 1 % of F per pair and
  // far below that in sums over many pairs (test_form_factor: analytic values, reciprocity).
  if (ratio > 6.0) return -1;
  if (ratio > 3.0) return 0;
  if (ratio > 1.5) return 1;
  if (ratio > 0.75) return 2;
  return 3;
}

namespace {

using Corners = std::array<Eigen::Vector3d, 3>;

// The source triangle with what the cell test needs: centroid, unit normal, radius (m).
struct Source {
  Corners v;
  Eigen::Vector3d centroid, unit_normal;
  double radius;
};

// Lower bound of the distance (m) from p to the source triangle: its plane's distance, or the
// distance to its centroid less its radius.
double distance_bound(const Eigen::Vector3d& p, const Source& s) {
  const Eigen::Vector3d d = p - s.centroid;
  return std::max(std::abs(s.unit_normal.dot(d)), d.norm() - s.radius);
}

// The cell rule: the 3-point interior rule (barycentrics 2/3, 1/6, 1/6), exact for quadratics,
// or Radon's 7-point rule (Stroud T2:5-1), exact for quintics.
double cell_rule(const Corners& c, const Eigen::Vector3d& n, const Source& src, bool quintic) {
  const auto at = [&](double a, double b, int k) {
    return point_triangle_form_factor(a * c[k] + b * c[(k + 1) % 3] + b * c[(k + 2) % 3], n,
                                      src.v[0], src.v[1], src.v[2]);
  };
  double sum = 0.0;
  if (!quintic) {
    for (int k = 0; k < 3; ++k) sum += at(2.0 / 3.0, 1.0 / 6.0, k);
    return sum / 3.0;
  }
  constexpr double a1 = 0.059715871789769820, b1 = 0.47014206410511509, w1 = 0.13239415278850618;
  constexpr double a2 = 0.79742698535308732, b2 = 0.10128650732345634, w2 = 0.12593918054482715;
  for (int k = 0; k < 3; ++k) sum += w1 * at(a1, b1, k) + w2 * at(a2, b2, k);
  return sum + 0.225 * at(1.0 / 3.0, 1.0 / 3.0, 0);
}

// Adds weight x the cell rule of cell c to sum, or splits c at its midpoints (up to depth
// more times) while the source is closer than twice the cell's radius: the point-to-triangle
// form factor varies over a cell on the scale of its distance to the source, so only the cells
// along a shared edge or a close approach need the fine levels (a uniform 4^level rule spent
// 192 evaluations on every touching pair). Cells in the order of their subdivision paths.
void add_cells(const Corners& c, int depth, const Eigen::Vector3d& n, const Source& src,
               bool quintic, double weight, double& sum) {
  const Eigen::Vector3d m = (c[0] + c[1] + c[2]) / 3.0;
  const double rc = std::max({(c[0] - m).norm(), (c[1] - m).norm(), (c[2] - m).norm()});
  if (depth == 0 || distance_bound(m, src) > 2.0 * rc) {
    sum += weight * cell_rule(c, n, src, quintic);
    return;
  }
  const Eigen::Vector3d m01 = 0.5 * (c[0] + c[1]), m12 = 0.5 * (c[1] + c[2]),
                        m20 = 0.5 * (c[2] + c[0]);
  add_cells({c[0], m01, m20}, depth - 1, n, src, quintic, weight / 4, sum);
  add_cells({m01, c[1], m12}, depth - 1, n, src, quintic, weight / 4, sum);
  add_cells({m20, m12, c[2]}, depth - 1, n, src, quintic, weight / 4, sum);
  add_cells({m01, m12, m20}, depth - 1, n, src, quintic, weight / 4, sum);
}

}  // namespace

double patch_form_factor_unoccluded(const PatchMesh& mesh, int i, int j, int level) {
  const auto src = corners(mesh, j);
  const Eigen::Vector3d& n = mesh.normal(i);
  const Corners recv = corners(mesh, i);
  if (level < 0)  // far apart: the centroid alone, O((size / distance)^2) relative error
    return point_triangle_form_factor((recv[0] + recv[1] + recv[2]) / 3.0, n, src[0], src[1],
                                      src[2]);
  // Per cell the 3-point rule, one order above the centroid rule, which left 1-2 % reciprocity
  // gaps at moderate distance. Levels 2 and 3 take the 7-point rule two subdivisions higher:
  // on 63,338 leaf pairs of the classroom's solve it spent 7 and 25 evaluations per pair
  // instead of 20 and 115, at a mean error of 0.2 % and 0.5 % of F (0.05 % and 0.13 % before).
  Source s{src, mesh.centroid(j), mesh.normal(j), patch_radius(mesh, j)};
  double sum = 0.0;
  const bool quintic = level >= 2;
  add_cells(recv, quintic ? level - 2 : level, n, s, quintic, 1.0, sum);
  return sum;
}

double patch_form_factor(const PatchMesh& mesh, const RayEngine& engine, int i, int j, int rays,
                         std::uint64_t seed) {
  const double f = patch_form_factor_unoccluded(mesh, i, j, form_factor_quadrature_level(mesh, i, j));
  if (f <= 0.0 || rays <= 0) return f;
  const auto a = corners(mesh, i);
  const auto b = corners(mesh, j);
  std::vector<Ray> segments(rays);
  for (int k = 0; k < rays; ++k) {
    const auto u = [&](int c) { return hash_uniform(seed, i, j, 4 * k + c); };
    const Eigen::Vector3d p = sample_triangle_stratum(a[0], a[1], a[2], k, u(0), u(1));
    const Eigen::Vector3d q = sample_triangle_stratum(b[0], b[1], b[2], k / 4 + k, u(2), u(3));
    segments[k].origin = p.cast<float>();
    segments[k].direction = (q - p).cast<float>();
    segments[k].t_near = 1e-4f;
    segments[k].t_far = 1.0f - 1e-4f;
    segments[k].ignore0 = i;
    segments[k].ignore1 = j;
  }
  std::vector<unsigned char> hit(rays);
  engine.occluded(segments, hit);
  const auto blocked = std::count(hit.begin(), hit.end(), 1);
  return f * static_cast<double>(rays - blocked) / rays;
}

}  // namespace relrad
