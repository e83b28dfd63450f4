// A solution evaluated at reference points, and the error measures (reference_points.hpp).
#include "reference_points.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <tbb/parallel_for.h>

#include "view/scene_view.hpp"

namespace relrad {

namespace {

// The mesh surface each reference surface name means: the same name, or the one mesh surface
// "shape:name" (a mesh file's group inside a named or unnamed shape).
std::map<std::string, int> match_surfaces(const PatchMesh& mesh, const ReferenceFile& r) {
  const std::vector<std::string>& names = mesh.surface_names();
  std::map<std::string, int> index;
  for (const ReferencePoint& p : r.points) {
    if (index.count(p.surface)) continue;
    std::vector<int> found;
    for (int s = 0; s < static_cast<int>(names.size()); ++s) {
      const std::string& n = names[s];
      if (n == p.surface) {
        found = {s};
        break;
      }
      if (n.size() > p.surface.size() && n.ends_with(":" + p.surface)) found.push_back(s);
    }
    if (found.size() != 1) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw ReferenceError(r.file + ":" + std::to_string(p.line) + ": surface \"" + p.surface +
                           "\" is " + (found.empty() ? "not" : "ambiguous") +
                           " in the scene (surfaces: " + list + "): wrong scene?");
    }
    index[p.surface] = found[0];
  }
  return index;
}

// The point of triangle (a, b, c) closest to p, as barycentric weights (u, v) of b and c
// (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector2d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {d1 / (d1 - d3), 0};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {0, d2 / (d2 - d6)};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  return {vb * denom, vc * denom};
}

Eigen::Vector3d at_barycentric(const PatchMesh& mesh, int face, double u, double v) {
  const auto [a, b, c] = mesh.triangle(face);
  return (1 - u - v) * mesh.point(a) + u * mesh.point(b) + v * mesh.point(c);
}

enum class Found { ShortRay, LongerRay, Nearest, NearestOtherSurface };

struct Location {
  int face = -1;
  float u = 0, v = 0;
  Found how = Found::ShortRay;
};

// See evaluate_at_points: rays along -n from just in front of the point, then the nearest face.
Location locate(const SceneView& view, const ReferencePoint& p, int surface,
                const std::vector<int>& surface_faces) {
  bool other = false;
  const std::pair<double, double> rays[] = {{1e-5, 2e-5}, {5e-5, 1e-4}};  // offset, length (m)
  for (int i = 0; i < 2; ++i) {
    Ray ray;
    ray.origin = (p.position + rays[i].first * p.normal).cast<float>();
    ray.direction = (-p.normal).cast<float>();
    ray.t_far = static_cast<float>(rays[i].second);
    const Hit h = view.engine().closest_hit(ray);
    if (h.face >= 0 && view.mesh().surface(h.face) == surface)
      return {h.face, h.u, h.v, i == 0 ? Found::ShortRay : Found::LongerRay};
    other = other || h.face >= 0;
  }
  Location best{-1, 0, 0, other ? Found::NearestOtherSurface : Found::Nearest};
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int f : surface_faces) {
    const auto [a, b, c] = view.mesh().triangle(f);
    const Eigen::Vector2d uv = closest_barycentric(p.position, view.mesh().point(a),
                                                   view.mesh().point(b), view.mesh().point(c));
    const double d2 = (at_barycentric(view.mesh(), f, uv[0], uv[1]) - p.position).squaredNorm();
    if (d2 < best_d2)
      best_d2 = d2, best.face = f, best.u = static_cast<float>(uv[0]),
      best.v = static_cast<float>(uv[1]);
  }
  return best;
}

}  // namespace

PointValues evaluate_at_points(const SceneView& view, const ReferenceFile& r) {
  check_grid(r, view.grid());
  const PatchMesh& mesh = view.mesh();
  const std::map<std::string, int> surface = match_surfaces(mesh, r);
  std::vector<std::vector<int>> faces_of(mesh.surface_names().size());
  for (int f = 0; f < mesh.face_count(); ++f) faces_of[mesh.surface(f)].push_back(f);

  const int n = static_cast<int>(r.points.size()), bins = view.bins();
  PointValues out;
  out.element.resize(n, bins);
  out.view.resize(n, bins);
  out.face.assign(n, -1);
  out.distance_m.assign(n, 0.0);
  std::vector<Found> how(n);
  tbb::parallel_for(0, n, [&](int k) {
    const ReferencePoint& p = r.points[k];
    const int s = surface.at(p.surface);
    const Location at = locate(view, p, s, faces_of[s]);
    out.face[k] = at.face;
    how[k] = at.how;
    out.distance_m[k] = (at_barycentric(mesh, at.face, at.u, at.v) - p.position).norm();
    out.element.row(k) = view.solution().reflected.row(at.face).cast<double>();
    std::vector<float> radiance(bins);
    view.reflected_radiance(at.face, at.u, at.v, radiance.data());
    for (int b = 0; b < bins; ++b) out.view(k, b) = std::numbers::pi * radiance[b];
  });
  for (Found h : how) {
    out.found_by.push_back(static_cast<int>(h));
    out.longer_ray += h == Found::LongerRay;
    out.nearest_face += h == Found::Nearest || h == Found::NearestOtherSurface;
    out.other_surface += h == Found::NearestOtherSurface;
  }
  return out;
}

bool is_smooth(const ReferencePoint& p) {
  return p.edge_m >= smooth_interior_edge_m && p.clear_m >= smooth_interior_edge_m &&
         (p.lit == 0.0 || p.lit == 1.0);
}

double relative_l2_error(const ReferenceFile& r, const Eigen::MatrixXd& values,
                         double min_edge_m) {
  return relative_l2_error(r, values, [&](const ReferencePoint& p) { return p.edge_m >= min_edge_m; });
}

double relative_l2_error(const ReferenceFile& r, const Eigen::MatrixXd& values,
                         const std::function<bool(const ReferencePoint&)>& keep) {
  const Eigen::VectorXd width = r.bin_widths();
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const ReferencePoint& p = r.points[k];
    if (!keep(p)) continue;
    const Eigen::VectorXd d = values.row(k).transpose() - p.reflected;
    num += p.weight_m2 * d.cwiseProduct(d).dot(width);
    den += p.weight_m2 * p.reflected.cwiseProduct(p.reflected).dot(width);
  }
  return den > 0.0 ? std::sqrt(num / den) : std::nan("");
}

std::vector<SurfaceBias> surface_bias(const ReferenceFile& r, const Eigen::MatrixXd& values) {
  const Eigen::VectorXd width = r.bin_widths();
  std::vector<SurfaceBias> out;
  std::map<std::string, std::size_t> index;
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const ReferencePoint& p = r.points[k];
    auto [it, added] = index.try_emplace(p.surface, out.size());
    if (added) out.push_back({p.surface});
    SurfaceBias& s = out[it->second];
    s.points += 1;
    s.weight_m2 += p.weight_m2;
    s.reference_w_m2 += p.weight_m2 * p.reflected.dot(width);
    s.solver_w_m2 += p.weight_m2 * values.row(k).dot(width);
    s.smooth_points += is_smooth(p);
  }
  for (SurfaceBias& s : out) {
    s.reference_w_m2 /= s.weight_m2, s.solver_w_m2 /= s.weight_m2;
    if (s.smooth_points > 0)
      s.smooth_error = relative_l2_error(r, values, [&](const ReferencePoint& p) {
        return p.surface == s.surface && is_smooth(p);
      });
  }
  return out;
}

const SurfaceBias& worst_surface(const std::vector<SurfaceBias>& surfaces) {
  return *std::max_element(surfaces.begin(), surfaces.end(), [](const auto& a, const auto& b) {
    return std::abs(std::log(a.ratio())) < std::abs(std::log(b.ratio()));
  });
}

}  // namespace relrad
