// Development tool (not a benchmark, not a reference): writes a file in the path-traced reference
// format (tests/support/reference_points.hpp) whose values are a relrad solve's own vertex
// reconstruction, so bench_accuracy and tests/accuracy can be run before a path-traced reference
// exists. Its figures measure relrad against a finer relrad, never against the truth; the file
// says so in its first line. Do not commit its output as a reference.
// Usage: make_self_reference SCENE.json OUT.csv [SETTING=patch_count=30000] [POINTS=20000] [SEED=1]
//                            [VALUES=view|element]
// (view: the vertex reconstruction, smoother and so the better stand-in; element: the element
// values, so that bench_accuracy at the same setting shows how far the view's values are from
// the elements').
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "accuracy_setting.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "radiosity/solver.hpp"
#include "reference_points.hpp"
#include "view/scene_view.hpp"

using namespace relrad;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_self_reference SCENE.json OUT.csv [SETTING] [POINTS] [SEED] "
                         "[view|element]\n"
                         "  SETTING keys:\n%s", setting_keys_help().c_str());
    return 2;
  }
  const std::string setting_text = argc > 3 ? argv[3] : "patch_count=30000";
  const int points = argc > 4 ? std::atoi(argv[4]) : 20000;
  const unsigned seed = argc > 5 ? static_cast<unsigned>(std::atoi(argv[5])) : 1u;
  const std::string kind = argc > 6 ? argv[6] : "view";
  if (kind != "view" && kind != "element") {
    std::fprintf(stderr, "VALUES must be view or element, got \"%s\"\n", kind.c_str());
    return 2;
  }
  try {
    const AccuracySetting setting = parse_setting(setting_text);
    Diagnostics diagnostics;
    Scene scene = setting.meshing ? load_scene(argv[1], diagnostics, *setting.meshing)
                                  : load_scene(argv[1], diagnostics);
    const Solution solution = solve_radiosity(std::move(scene), setting.solver);
    const SceneView view(solution);
    const ReferenceFile r =
        sample_self_reference(view, points, seed, argv[1], setting_text,
                              kind == "element" ? SelfValues::Element : SelfValues::View);
    write_reference(argv[2], r);
    std::printf("wrote %s: %zu points, %s values of a %d-face relrad solve (%s), NOT path-traced\n",
                argv[2], r.points.size(), kind.c_str(), solution.scene.mesh.face_count(),
                setting_text.c_str());
  } catch (const InputError& e) {
    e.diagnostics().print(std::cerr);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 1;
  }
}
