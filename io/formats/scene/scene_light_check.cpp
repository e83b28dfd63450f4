// Light that cannot light the scene: a surface whose front side sees no other surface's front
// (a rectangle with u x v pointing out of the room renders as a black window), and an emitter
// whose light mostly leaves the scene or lands on back sides.
#include <vector>

#include "io/formats/scene/scene_reader_detail.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/exit_rays.hpp"

namespace relrad::detail {

namespace {

// 16 stratified cosine rays a patch (and more on large patches, by area): a surface of a few
// patches gets a hundred or more, so a fraction near 1 is not chance.
constexpr int rays_per_patch = 16;
// "Mostly": nine tenths of an emitter's light lost. A sphere lamp over a ground (the sun
// example) loses about half to the sky, as a lamp in an open scene should.
constexpr double emitter_lost_warning = 0.9;

}  // namespace

void SceneReader::check_light_paths(const Scene& scene) {
  const PatchMesh& mesh = scene.mesh;
  const int surfaces = static_cast<int>(mesh.surface_names().size());
  if (mesh.face_count() == 0 || surfaces < 2) return;
  const RayEngine engine(mesh);
  std::vector<double> area(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) area[f] = mesh.area(f);
  const Exits exits = exit_fractions(mesh, engine, rays_per_patch, area, 1);
  std::vector<double> lost(surfaces, 0.0), total(surfaces, 0.0);
  std::vector<bool> emits(surfaces, false), any_front(surfaces, false);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const int s = mesh.surface(f);
    const double gone = exits.escape[f] + exits.back[f];
    lost[s] += area[f] * gone;
    total[s] += area[f];
    any_front[s] = any_front[s] || gone < 1.0;
    const auto& emission = scene.materials[mesh.material(f)].emission;
    emits[s] = emits[s] || (emission && emission->max_value() > 0.0);
  }
  for (int s = 0; s < surfaces && s < static_cast<int>(m_pending.size()); ++s) {
    if (total[s] <= 0.0) continue;
    const std::string name = "surface \"" + mesh.surface_names()[s] + "\"";
    if (!any_front[s]) {
      m_checker.warning(m_pending[s].pointer,
                        name + " faces away from every other surface: no ray from its front side "
                               "meets the front of another surface, so it " +
                            (emits[s] ? "lights nothing" : "is seen only from behind (black)") +
                            "; turn it around (for a rectangle, swap u and v)");
    } else if (emits[s] && lost[s] / total[s] >= emitter_lost_warning) {
      m_checker.warning(m_pending[s].pointer,
                        std::to_string(static_cast<int>(100.0 * lost[s] / total[s] + 0.5)) +
                            "% of the light of emitting " + name +
                            " leaves the scene or lands on back sides: does its front side "
                            "face the scene?");
    }
  }
}

}  // namespace relrad::detail
