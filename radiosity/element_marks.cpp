#include "radiosity/element_marks.hpp"

#include <algorithm>
#include <cmath>

#include "mesh/patch_mesh.hpp"
#include "mesh/refine.hpp"

namespace relrad {

namespace {

// Bounding-box diagonal of a face, m.
double diagonal(const PatchMesh& mesh, int f) {
  const auto t = mesh.triangle(f);
  const Eigen::Vector3d a = mesh.point(t[0]), b = mesh.point(t[1]), c = mesh.point(t[2]);
  return (a.cwiseMax(b).cwiseMax(c) - a.cwiseMin(b).cwiseMin(c)).norm();
}

}  // namespace

std::vector<unsigned char> mark_radiosity_jumps(const PatchMesh& mesh,
                                                std::span<const double> radiosity,
                                                double threshold, double min_diagonal_m,
                                                std::span<const double> within,
                                                double reference_area_m2, int max_levels) {
  const std::vector<std::array<int, 3>> neighbours = edge_neighbours(mesh);
  std::vector<unsigned char> marks(mesh.face_count(), 0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    double jump = 0.0;
    for (int g : neighbours[f])
      if (g >= 0) jump = std::max(jump, std::abs(radiosity[f] - radiosity[g]));
    if (!within.empty()) jump = std::max(jump, within[f]);
    if (reference_area_m2 > 0.0) jump *= std::sqrt(mesh.area(f) / reference_area_m2);
    const double d = diagonal(mesh, f);
    if (!(jump > threshold) || d < min_diagonal_m) continue;
    int levels = 1;
    for (double limit = 4.0 * threshold, size = 0.5 * d;
         levels < max_levels && jump > limit && size >= min_diagonal_m; limit *= 4.0, size *= 0.5)
      ++levels;
    marks[f] = static_cast<unsigned char>(levels);
  }
  return marks;
}

std::vector<double> variation_across(const PatchMesh& mesh, std::span<const double> gradient,
                                     std::span<const double> penumbra,
                                     std::span<const double> reflectance) {
  if (gradient.empty() && penumbra.empty()) return {};
  std::vector<double> out(mesh.face_count(), 0.0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const double smooth = gradient.empty() ? 0.0 : gradient[f] * diagonal(mesh, f);
    const double shadow = penumbra.empty() ? 0.0 : penumbra[f];
    out[f] = reflectance[f] * std::max(smooth, shadow);
  }
  return out;
}

}  // namespace relrad
