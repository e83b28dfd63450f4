// `relrad check SCENE.json`: load and validate a scene, print what it holds.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "io/cli/cli.hpp"
#include "io/cli/progress.hpp"
#include "io/diagnostics.hpp"
#include "io/guards/resource_guard.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/cie.hpp"

namespace relrad {

namespace {

std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

std::string general(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", x);
  return buffer;
}

void print_materials(const Scene& scene, std::ostream& out) {
  std::vector<int> faces(scene.materials.size(), 0);
  std::vector<double> area(scene.materials.size(), 0.0);
  for (int f = 0; f < scene.mesh.face_count(); ++f) {
    ++faces[scene.mesh.material(f)];
    area[scene.mesh.material(f)] += scene.mesh.area(f);
  }
  out << "Materials: " << scene.materials.size() << "\n";
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    out << "  " << m.name << ": " << faces[i] << " patches, " << general(area[i]) << " m^2\n"
        << "    reflectance: " << m.reflectance.describe() << "\n";
    if (m.emission)
      out << "    emission:    " << m.emission->describe() << "; luminance "
          << general(spectrum_luminance(*m.emission)) << " cd/m^2\n";
  }
}

void print_summary(const Scene& scene, std::ostream& out) {
  const MeshingReport& r = scene.meshing;
  out << "Scene: " << scene.source_file << " (FNV-1a " << scene.source_hash << ")\n"
      << "Patches: " << scene.mesh.face_count() << " triangles, " << scene.mesh.vertex_count()
      << " vertices, total area " << general(scene.mesh.total_area()) << " m^2\n"
      << "Wavelength grid: " << scene.grid.bins() << " log-spaced bins, "
      << fixed(scene.grid.min_nm(), 1) << "-" << fixed(scene.grid.max_nm(), 1)
      << " nm; observers up to beta = " << fixed(scene.max_beta, 4) << "\n"
      << "Meshing: edges " << general(r.edge_min_m) << " / " << general(r.edge_median_m) << " / "
      << general(r.edge_max_m) << " m (min / median / max), " << fixed(100 * r.edge_within_target, 1)
      << "% within 0.5-1.5x target";
  if (r.patch_count_edge_m > 0)
    out << "; patch_count edge " << general(r.patch_count_edge_m) << " m after "
        << r.patch_count_passes << " pass(es)";
  out << "; removed " << r.degenerate_removed << " degenerate, " << r.duplicates_removed
      << " duplicate faces\n";
  print_materials(scene, out);
  out << "Warnings: " << scene.warnings.size() << "\n";
  for (const std::string& w : scene.warnings) out << "  " << w << "\n";
}

}  // namespace

CommandAction add_check_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app.add_option("scene", *file, "Scene description (JSON)")->required();
  app.add_flag("-q,--quiet", *quiet, "No progress bar");
  return [file, quiet]() {
    Diagnostics diagnostics;
    SceneLimits limits;
    limits.before_meshing = [&file](double patches, int) {
      check_memory("meshing " + *file, meshing_memory(patches));
    };
    Scene scene;
    {
      ProgressBar progress(*quiet, {{"meshing", 1.0}});
      progress.update("meshing", 0.0);
      // InputError: printed by run_cli (the bar's line is ended first, by its destructor).
      scene = load_scene(*file, diagnostics, limits,
                         [&progress](double f) { progress.update("meshing", f); });
    }
    print_summary(scene, std::cout);
    std::cout << "OK: the scene is valid\n";
    return exit_ok;
  };
}

}  // namespace relrad
