// A stand-in reference sampled from a relrad solution itself (reference_points.hpp): for
// developing the accuracy pipeline before a path-traced reference exists, and for checking it
// (a solution measured against points sampled from itself has element error 0).
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "reference_points.hpp"
#include "view/scene_view.hpp"

namespace relrad {

namespace {

using Segment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

// Per surface, the edges that only one of its faces has: its boundary, and its creases (the
// patch mesh splits vertices there, so a crease is two boundary edges).
std::vector<std::vector<Segment>> boundary_segments(const PatchMesh& mesh) {
  std::map<std::pair<int, int>, int> count;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int i = 0; i < 3; ++i)
      ++count[std::minmax(t[i], t[(i + 1) % 3])];
  }
  std::vector<std::vector<Segment>> out(mesh.surface_names().size());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int i = 0; i < 3; ++i)
      if (count[std::minmax(t[i], t[(i + 1) % 3])] == 1)
        out[mesh.surface(f)].emplace_back(mesh.point(t[i]), mesh.point(t[(i + 1) % 3]));
  }
  return out;
}

double distance_to_segments(const Eigen::Vector3d& p, const std::vector<Segment>& segments) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : segments) {
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

bool emits(const SceneView& view, int face) {
  const Spectrum* e = view.emission(face);
  return e && e->max_value() > 0.0;
}

std::string grid_comments(const WavelengthGrid& grid) {
  std::ostringstream edges;
  edges.precision(10);
  for (double e : grid.edges_nm()) edges << ' ' << e;
  return "bin_edges_nm:" + edges.str();
}

}  // namespace

ReferenceFile sample_self_reference(const SceneView& view, int count, unsigned seed,
                                    const std::string& scene_name, const std::string& settings,
                                    SelfValues values) {
  const PatchMesh& mesh = view.mesh();
  const int surfaces = static_cast<int>(mesh.surface_names().size());
  std::vector<std::vector<int>> faces(surfaces);
  std::vector<double> area(surfaces, 0.0);
  double lit_area = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    if (emits(view, f)) continue;
    faces[mesh.surface(f)].push_back(f);
    area[mesh.surface(f)] += mesh.area(f);
    lit_area += mesh.area(f);
  }
  const std::vector<std::vector<Segment>> boundary = boundary_segments(mesh);
  ReferenceFile r;
  r.bin_edges_nm = view.grid().edges_nm();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int s = 0; s < surfaces; ++s) {
    if (faces[s].empty()) continue;
    const int n = std::max(1, static_cast<int>(std::lround(count * area[s] / lit_area)));
    std::vector<double> face_area;
    for (int f : faces[s]) face_area.push_back(mesh.area(f));
    std::discrete_distribution<int> pick(face_area.begin(), face_area.end());
    for (int i = 0; i < n; ++i) {
      const int f = faces[s][pick(rng)];
      // Uniform on the triangle: (u, v) folded back into it.
      double u = unit(rng), v = unit(rng);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      const auto [a, b, c] = mesh.triangle(f);
      ReferencePoint p;
      p.surface = mesh.surface_names()[s];
      p.position = (1 - u - v) * mesh.point(a) + u * mesh.point(b) + v * mesh.point(c);
      p.normal = mesh.normal(f);
      p.weight_m2 = area[s] / n;
      p.edge_m = distance_to_segments(p.position, boundary[s]);
      std::vector<float> radiance(view.bins());
      view.reflected_radiance(f, static_cast<float>(u), static_cast<float>(v), radiance.data());
      if (values == SelfValues::Element)
        p.reflected = view.solution().reflected.row(f).transpose().cast<double>();
      else
        p.reflected = Eigen::Map<Eigen::VectorXf>(radiance.data(), view.bins()).cast<double>() *
                      std::numbers::pi;
      r.points.push_back(std::move(p));
    }
  }
  const std::string what =
      values == SelfValues::Element ? "the element values" : "the vertex reconstruction";
  r.comments = {"relrad SELF reference, NOT path-traced (tests/support/self_reference.cpp): " +
                    what + " of a relrad solve",
                "scene: " + scene_name,
                "solver_setting: " + settings,
                "points: " + std::to_string(r.points.size()) + ", seed: " + std::to_string(seed),
                "noise_rel_l2: 0",
                "bins: " + std::to_string(view.bins()),
                grid_comments(view.grid())};
  return r;
}

}  // namespace relrad
