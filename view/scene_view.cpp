#include "view/scene_view.hpp"

#include <numbers>

namespace relrad {

SceneView::SceneView(const Solution& solution)
    : m_solution(solution), m_engine(std::make_unique<RayEngine>(solution.scene.mesh)) {
  const int n = static_cast<int>(solution.vertex_reflected.rows());
  const int b = bins();
  m_vertex_radiance.resize(static_cast<size_t>(n) * b);
  m_vertex_total.assign(n, 0.0f);
  const double inv_pi = 1.0 / std::numbers::pi;
  for (int v = 0; v < n; ++v) {
    double total = 0.0;
    for (int i = 0; i < b; ++i) {
      double radiance = solution.vertex_reflected(v, i) * inv_pi;
      m_vertex_radiance[static_cast<size_t>(v) * b + i] = static_cast<float>(radiance);
      total += radiance * grid().width_nm(i);
    }
    m_vertex_total[v] = static_cast<float>(total);
  }
}

void SceneView::reflected_radiance(int face, float u, float v, float* out) const {
  using ConstVector = Eigen::Map<const Eigen::VectorXf>;
  auto [a, b, c] = mesh().triangle(face);
  const float w0 = 1.0f - u - v;
  const int n = bins();
  Eigen::Map<Eigen::VectorXf>(out, n) = w0 * ConstVector(vertex_radiance(a), n) +
                                        u * ConstVector(vertex_radiance(b), n) +
                                        v * ConstVector(vertex_radiance(c), n);
}

float SceneView::reflected_total(int face, float u, float v) const {
  auto [a, b, c] = mesh().triangle(face);
  return (1.0f - u - v) * m_vertex_total[a] + u * m_vertex_total[b] + v * m_vertex_total[c];
}

const Spectrum* SceneView::emission(int face) const {
  const auto& material = m_solution.scene.materials[mesh().material(face)];
  return material.emission ? &*material.emission : nullptr;
}

}  // namespace relrad
