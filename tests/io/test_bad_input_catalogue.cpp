// The catalogue of bad inputs (issue 7), through the relrad binary as a user runs it. Each case
// must end with exit code 1 (bad input) or 2 (command-line usage error), a message naming the
// input and the place, no crash, and the folder's files byte-for-byte as before: inputs
// untouched, no output, no partial output, no temporary left behind. Scene-file errors are
// checked line by line in test_bad_scenes.cpp (tests/scenes/bad/*.json, `// expect:` lines);
// here every one of those scenes is also given to `solve`.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <sys/stat.h>

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkPolyData.h>

#include "io/diagnostics.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "test_robust_support.hpp"
#include "formats/solution/test_vtk_rewrite.hpp"

namespace relrad {
namespace {

using namespace robust;

/// One folder for the whole suite: a small valid scene and its solution, damaged copies of the
/// solution and bad observer files.
class Catalogue : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder = new TempFolder("catalogue");
    const fs::path& dir = folder->path;
    write_bytes(dir / "scene.json", sphere_scene(300, 8));
    write_bytes(dir / "dark.json", sphere_scene(300, 8, false));
    // 300 patches x 4096 bins x 5 floats is 25 MB: over a 20 MB cap, far under any machine.
    write_bytes(dir / "wide.json", sphere_scene(300, 4096));
    const CliRun solved = run_relrad("solve -q " + (dir / "scene.json").string() + " -o " +
                                     (dir / "solution.vtp").string());
    ASSERT_EQ(solved.exit_code, 0) << solved.output;
    const std::string good = read_bytes(dir / "solution.vtp");
    write_bytes(dir / "half.vtp", good.substr(0, good.size() / 2));
    std::string flipped = good;
    for (std::size_t i = good.size() / 2; i < good.size() / 2 + 16; ++i) flipped[i] ^= 0xFF;
    write_bytes(dir / "flipped.vtp", flipped);
    write_bytes(dir / "empty.vtp", "");
    write_bytes(dir / "text.vtp", "this is not a VTK file\n");
    write_other_version(dir / "solution.vtp", dir / "v2.vtp");
    write_bytes(dir / "obs_beta1.json", R"({"beta": [1, 0, 0]})");
    write_bytes(dir / "obs_beta_fast.json", R"({"beta": [0.8, 0.8, 0]})");
    write_bytes(dir / "obs_beta_inf.json", R"({"beta": [1e999, 0, 0]})");
    write_bytes(dir / "obs_position_inf.json", R"({"position": [0, -1e999, 0]})");
    write_bytes(dir / "obs_fov.json", R"({"fov_deg": 180})");
    write_bytes(dir / "obs_size.json", R"({"size": "0x0"})");
    write_bytes(dir / "obs_spp.json", R"({"spp": 0})");
    write_bytes(dir / "obs_seed.json", R"({"seed": -3})");
    write_bytes(dir / "obs_syntax.json", R"({"beta": [0, )");
    write_bytes(dir / "obs_unknown.json", R"({"betta": [0, 0, 0]})");
    fs::create_directory(dir / "sub");
    make_issue13_files(dir);
  }

  /// Files for issue 13's cases: a scene reading a CSV and a mesh, links, FIFOs, folders and
  /// devices where files are expected, JSON nested 100,000 deep, and fly paths.
  static void make_issue13_files(const fs::path& dir) {
    const std::string head = R"({"format_version": 1, "wavelengths": {"max_beta": 0.5, "bins": 8},
        "meshing": {"patch_count": 300}, "materials": {"wall": {"reflectance": "grey",
        "emission": {"type": "blackbody", "temperature_k": 3000}}}, )";
    const auto scene = [&](const char* csv, std::vector<const char*> meshes) {
      std::string s = head + "\"spectra\": {\"grey\": {\"type\": \"tabulated\", \"file\": \"" + csv +
                      "\", \"column\": \"v\", \"extend\": \"clamp\"}}, \"shapes\": [{\"type\": "
                      "\"sphere\", \"center\": [0, 0, 0], \"radius\": 1, \"inward\": true, \"material\": \"wall\"}";
      for (const char* m : meshes)
        s += std::string(", {\"type\": \"mesh\", \"file\": \"") + m + "\", \"material\": \"wall\"}";
      return s + "]}";
    };
    write_bytes(dir / "crlf.csv", "nm,v\r\n300,0.5\r\n900,0.5\r\n");
    write_bytes(dir / "box.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write_bytes(dir / "csv_scene.json", scene("crlf.csv", {"box.obj"}));
    write_bytes(dir / "special_refs.json", scene("fifo.csv", {"fifo.obj", "zero.obj", "dir.obj"}));
    for (const char* fifo : {"fifo.vtp", "fifo.json", "fifo.obj", "fifo.csv"})
      ASSERT_EQ(::mkfifo((dir / fifo).c_str(), 0644), 0);
    fs::create_directory(dir / "dir.obj");
    fs::create_directory(dir / "dir.json");
    fs::create_symlink("/dev/zero", dir / "zero.obj");
    fs::create_symlink("solution.vtp", dir / "solution_link.png");
    fs::create_symlink("box.obj", dir / "box_link.vtp");
    fs::create_symlink("loop.json", dir / "loop.json");
    fs::create_hard_link(dir / "scene.json", dir / "scene_hard.vtp");
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    write_bytes(dir / "deep.json", "{\"format_version\": 1, \"x\": " + deep + "}");
    write_bytes(dir / "obs_deep.json", "{\"position\": " + deep + "}");
    write_bytes(dir / "obs_dup.json", R"({"seed": 1, "spp": 2, "seed": 3})");
    write_bytes(dir / "obs_parallel.json", R"({"forward": [0, 1, 0]})");
    const fs::path fly = dir / "fly";
    fs::create_directory(fly);
    const std::string uniform = R"({"format_version": 1, "worldline": {"type": "uniform",
        "start_m": [0, 0, 0.5], "beta": [0, 0, 0.1]}, "frames": {"count": 12, "duration_s": 1e-9}})";
    write_bytes(fly / "p12.json", uniform);
    write_bytes(fly / "frame_000001.json", uniform);
    fs::copy_file(dir / "solution.vtp", fly / "fields_000000.vtp");
    write_bytes(fly / "deep.json", "{\"format_version\": 1, \"worldline\": " + deep + "}");
    write_bytes(fly / "hyperbolic.json", R"({"format_version": 1, "worldline": {"type": "hyperbolic",
        "start_m": [0, 0, 0.5], "direction": [0, 0, 1], "acceleration_m_s2": 1e19},
        "frames": {"count": 12, "duration_s": 1e-6}})");
    write_bytes(fly / "along_up.json", R"({"format_version": 1, "worldline": {"type": "uniform",
        "start_m": [0, 0, 0.5], "beta": [0, 0.1, 0]}, "frames": {"count": 12, "duration_s": 1e-9}})");
    write_bytes(fly / "through_look_at.json", R"({"format_version": 1, "worldline": {"type": "keyframes",
        "keyframes": [{"time_s": 0, "position_m": [-0.5, 0, 0]}, {"time_s": 1e-8, "position_m": [0.5, 0, 0]}]},
        "camera": {"orientation": "look_at", "look_at_m": [0, 0, 0]}, "frames": {"count": 11}})");
    write_bytes(fly / "ten_million.json", R"({"format_version": 1, "worldline": {"type": "uniform",
        "start_m": [0, 0, 0.5], "beta": [0, 0, 0.1]}, "frames": {"count": 10000000, "duration_s": 1e-9}})");
    write_bytes(fly / "dup.json", R"({"format_version": 1, "worldline": {"type": "uniform",
        "start_m": [0, 0, 0.5], "beta": [0, 0, 0.1], "beta": [0, 0, 0.2]}, "frames": {"count": 2, "duration_s": 1e-9}})");
  }
  static void TearDownTestSuite() {
    delete folder;
    folder = nullptr;
  }

  /// The solution rewritten by VTK with relrad_format_version 2 (as a newer relrad would).
  static void write_other_version(const fs::path& in, const fs::path& out) {
    test::rewrite_solution(in, out, [](vtkPolyData* poly) {
      vtkDoubleArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("relrad_format_version"))
          ->SetValue(0, 2.0);
    });
  }

  static TempFolder* folder;
};
TempFolder* Catalogue::folder = nullptr;

struct BadCase {
  const char* name;
  const char* arguments;  ///< "@" stands for the suite's folder
  int exit_code;
  std::vector<const char*> message;  ///< each must appear in the output
  const char* env = "";
};

std::string expand(const std::string& text, const fs::path& dir) {
  std::string out;
  for (char c : text) out += c == '@' ? dir.string() : std::string(1, c);
  return out;
}

// input -> exit code, the message parts that name the input and the place.
const BadCase cases[] = {
    // solve: outputs
    {"solve_output_is_input", "solve @/scene.json -o @/scene.json", 2, {"@/scene.json", "is the scene file"}},
    {"solve_output_is_input_by_another_path", "solve @/scene.json -o @/sub/../scene.json", 2, {"is the scene file"}},
    {"solve_output_folder_missing", "solve @/scene.json -o @/nowhere/out.vtp", 1, {"@/nowhere", "does not exist"}},
    {"solve_output_folder_is_a_file", "solve @/scene.json -o @/scene.json/out.vtp", 1, {"is not a folder"}},
    {"solve_output_is_a_folder", "solve @/scene.json -o @/sub", 2, {"@/sub", "is a folder"}},
    // solve: inputs and usage
    {"solve_scene_missing", "solve @/none.json -o @/out.vtp", 1, {"@/none.json", "cannot open scene file"}},
    {"solve_scene_is_a_solution", "solve @/solution.vtp -o @/out.vtp", 1, {"solution.vtp:1:1", "JSON syntax error"}},
    {"solve_no_output_option", "solve @/scene.json", 2, {"--output"}},
    {"solve_unknown_option", "solve @/scene.json -o @/out.vtp --frobnicate", 2, {"--frobnicate"}},
    {"solve_threads_negative", "solve @/scene.json -o @/out.vtp --threads -1", 2, {"--threads"}},
    {"solve_tolerance_zero", "solve @/scene.json -o @/out.vtp --tolerance 0", 2, {"--tolerance"}},
    {"solve_too_big_for_memory", "solve @/wide.json -o @/out.vtp", 1,
     {"solving @/wide.json", "memory", "meshing.patch_count", "wavelengths.bins"}, "RELRAD_MEMORY_LIMIT_MB=20"},
    // view: outputs
    {"view_output_is_input", "view @/solution.vtp -o @/solution_link.png", 2, {"@/solution_link.png", "is the solution file"}},
    {"view_output_not_an_image", "view @/solution.vtp -o @/solution.vtp", 2, {"@/solution.vtp", ".exr or .png"}},
    {"view_output_folder_missing", "view -q @/solution.vtp -o @/nowhere/a.exr", 1, {"@/nowhere", "does not exist"}},
    {"view_output_folder_is_a_file", "view -q @/solution.vtp -o @/scene.json/a.exr", 1, {"is not a folder"}},
    {"view_output_unknown_format", "view @/solution.vtp -o @/a.jpg", 2, {"@/a.jpg", ".exr or .png"}},
    // view and probe: damaged solution files
    {"view_solution_truncated", "view @/half.vtp -o @/a.exr", 1, {"@/half.vtp", "truncated"}},
    {"view_solution_corrupted", "view @/flipped.vtp -o @/a.exr", 1, {"@/flipped.vtp", "corrupted"}},
    {"view_solution_other_version", "view @/v2.vtp -o @/a.exr", 1, {"@/v2.vtp", "format version 2", "reads version 1"}},
    {"view_solution_empty", "view @/empty.vtp -o @/a.exr", 1, {"@/empty.vtp", "empty"}},
    {"view_solution_not_vtk", "view @/text.vtp -o @/a.exr", 1, {"@/text.vtp", "not a VTK XML file"}},
    {"view_solution_is_a_scene", "view @/scene.json -o @/a.exr", 1, {"@/scene.json", "not a VTK XML file"}},
    {"probe_solution_truncated", "probe @/half.vtp --direction 1,0,0", 1, {"@/half.vtp", "truncated"}},
    {"probe_solution_corrupted", "probe @/flipped.vtp --direction 1,0,0", 1, {"@/flipped.vtp", "corrupted"}},
    {"probe_solution_other_version", "probe @/v2.vtp --direction 1,0,0", 1, {"@/v2.vtp", "format version 2"}},
    {"probe_solution_missing", "probe @/none.vtp --direction 1,0,0", 1, {"@/none.vtp", "does not exist"}},
    {"probe_direction_zero", "probe @/solution.vtp --direction 0,0,0", 2, {"--direction"}},
    {"probe_direction_nan", "probe @/solution.vtp --direction nan,0,0", 2, {"--direction"}},
    // observer velocity: command line (usage error) and observer file (bad input)
    {"view_beta_one", "view @/solution.vtp -o @/a.exr --beta 1,0,0", 2, {"--beta", "must be < 1"}},
    {"view_beta_above_one", "view @/solution.vtp -o @/a.exr --beta 0.8,0.8,0", 2, {"--beta", "must be < 1"}},
    {"view_beta_nan", "view @/solution.vtp -o @/a.exr --beta nan,0,0", 2, {"--beta", "finite"}},
    {"view_beta_inf", "view @/solution.vtp -o @/a.exr --beta inf,0,0", 2, {"--beta", "finite"}},
    {"view_beta_two_numbers", "view @/solution.vtp -o @/a.exr --beta 0.5,0", 2, {"--beta", "three numbers"}},
    {"probe_beta_one", "probe @/solution.vtp --direction 1,0,0 --beta 0,-1,0", 2, {"--beta", "must be < 1"}},
    {"probe_beta_nan", "probe @/solution.vtp --direction 1,0,0 --beta 0,nan,0", 2, {"--beta", "finite"}},
    {"observer_beta_one", "view @/solution.vtp -o @/a.exr --observer @/obs_beta1.json", 1, {"obs_beta1.json:/beta", "must be < 1"}},
    {"observer_beta_above_one", "probe @/solution.vtp --direction 1,0,0 --observer @/obs_beta_fast.json", 1, {"obs_beta_fast.json:/beta", "must be < 1"}},
    {"observer_beta_infinite", "view @/solution.vtp -o @/a.exr --observer @/obs_beta_inf.json", 1, {"obs_beta_inf.json", "number overflow parsing '1e999'"}},
    {"observer_position_infinite", "view @/solution.vtp -o @/a.exr --observer @/obs_position_inf.json", 1, {"obs_position_inf.json", "number overflow parsing '-1e999'"}},
    // resolution
    {"view_size_zero", "view @/solution.vtp -o @/a.exr --size 0x0", 2, {"--size", "1..32768"}},
    {"view_size_zero_height", "view @/solution.vtp -o @/a.exr --size 640x0", 2, {"--size", "1..32768"}},
    {"view_size_absurd", "view @/solution.vtp -o @/a.exr --size 100000x100000", 2, {"--size", "1..32768"}},
    {"view_size_negative", "view @/solution.vtp -o @/a.exr --size -640x480", 2, {"--size"}},
    {"view_size_not_a_size", "view @/solution.vtp -o @/a.exr --size big", 2, {"--size", "WIDTHxHEIGHT"}},
    {"view_size_too_big_for_memory", "view @/solution.vtp -o @/a.exr --size 32768x32768", 1,
     {"32768x32768", "memory", "--size"}, "RELRAD_MEMORY_LIMIT_MB=1000"},
    {"observer_size_zero", "view @/solution.vtp -o @/a.exr --observer @/obs_size.json", 1, {"obs_size.json:/size"}},
    {"view_spp_zero", "view @/solution.vtp -o @/a.exr --spp 0", 2, {"--spp", "1..65536"}},
    {"observer_spp_zero", "view @/solution.vtp -o @/a.exr --observer @/obs_spp.json", 1, {"obs_spp.json:/spp"}},
    {"observer_seed_negative", "view @/solution.vtp -o @/a.exr --observer @/obs_seed.json", 1, {"obs_seed.json:/seed"}},
    // field of view outside (0, 180) degrees
    {"view_fov_zero", "view @/solution.vtp -o @/a.exr --fov 0", 2, {"--fov", "(0, 180)"}},
    {"view_fov_180", "view @/solution.vtp -o @/a.exr --fov 180", 2, {"--fov", "(0, 180)"}},
    {"view_fov_negative", "view @/solution.vtp -o @/a.exr --fov -5", 2, {"--fov", "(0, 180)"}},
    {"view_fov_nan", "view @/solution.vtp -o @/a.exr --fov nan", 2, {"--fov", "finite"}},
    {"view_fov_huge", "view @/solution.vtp -o @/a.exr --fov 1e9", 2, {"--fov", "(0, 180)"}},
    {"observer_fov_180", "view @/solution.vtp -o @/a.exr --observer @/obs_fov.json", 1, {"obs_fov.json:/fov_deg", "(0, 180)"}},
    // observer file itself
    {"observer_syntax_error", "view @/solution.vtp -o @/a.exr --observer @/obs_syntax.json", 1, {"obs_syntax.json"}},
    {"observer_unknown_key", "view @/solution.vtp -o @/a.exr --observer @/obs_unknown.json", 1, {"obs_unknown.json:/betta", "unknown key"}},
    {"observer_missing", "view @/solution.vtp -o @/a.exr --observer @/none.json", 1, {"@/none.json", "cannot open"}},
    {"view_threads_negative", "view @/solution.vtp -o @/a.exr --threads -1", 2, {"--threads"}},
    {"view_sky_value_negative", "view @/solution.vtp -o @/a.exr --sky uniform --sky-value -1", 2, {"--sky-value"}},
    {"view_wavelength_zero", "view @/solution.vtp -o @/a.exr --wavelengths 0", 2, {"--wavelengths"}},
    // issue 13, class 1: no output may be an input (by identity), be named twice, or not be a
    // regular file; exit 2 before any work
    {"solve_output_is_a_csv_of_the_scene", "solve @/csv_scene.json -o @/crlf.csv", 2, {"@/crlf.csv", "is the spectrum file"}},
    {"solve_output_is_a_mesh_of_the_scene", "solve @/csv_scene.json -o @/box.obj", 2, {"@/box.obj", "is the mesh file"}},
    {"solve_output_links_to_a_mesh", "solve @/csv_scene.json -o @/box_link.vtp", 2, {"@/box_link.vtp", "is the mesh file"}},
    {"solve_output_hard_link_of_scene", "solve @/scene.json -o @/scene_hard.vtp", 2, {"@/scene_hard.vtp", "is the scene file"}},
    {"solve_output_is_a_fifo", "solve @/scene.json -o @/fifo.vtp", 2, {"@/fifo.vtp", "is a FIFO"}},
    {"solve_output_is_dev_null", "solve @/scene.json -o /dev/null", 2, {"/dev/null", "is a character device"}},
    {"solve_output_is_a_symlink_loop", "solve @/scene.json -o @/loop.json", 2, {"@/loop.json", "symlink loop"}},
    {"view_fields_is_the_image", "view @/solution.vtp -o @/x.png --fields @/x.png", 2, {"--fields", ".vtp"}},
    {"view_fields_is_the_apparent_mesh", "view @/solution.vtp -o @/x.png --fields @/f.vtp --apparent-mesh @/./f.vtp", 2, {"@/./f.vtp", "write it twice"}},
    {"view_same_image_twice", "view @/solution.vtp -o @/x.png -o @/sub/../x.png", 2, {"@/sub/../x.png", "write it twice"}},
    {"view_fields_is_the_solution", "view @/solution.vtp -o @/x.png --fields @/solution.vtp", 2, {"is the solution file"}},
    {"fly_fields_overwrite_the_solution", "fly -q @/fly/fields_000000.vtp @/fly/p12.json -o @/fly --fields --frames 0:2", 2, {"fields_000000.vtp", "is the solution file"}},
    {"fly_sidecar_overwrites_the_path", "fly -q @/solution.vtp @/fly/frame_000001.json -o @/fly", 2, {"frame_000001.json", "is the path file"}},
    {"fly_output_folder_is_a_file", "fly -q @/solution.vtp @/fly/p12.json -o @/scene.json", 1, {"@/scene.json", "not a folder"}},
    // class 3: every input a bounded regular file, JSON nesting capped, frame count capped
    {"check_json_nested_100000_deep", "check @/deep.json", 1, {"@/deep.json:1:", "nested deeper than 64"}},
    {"observer_json_nested_100000_deep", "view @/solution.vtp -o @/a.exr --observer @/obs_deep.json", 1, {"@/obs_deep.json:1:", "nested deeper than 64"}},
    {"path_json_nested_100000_deep", "fly -q @/solution.vtp @/fly/deep.json -o @/fly", 1, {"@/fly/deep.json:1:", "nested deeper than 64"}},
    {"check_scene_is_a_fifo", "check @/fifo.json", 1, {"@/fifo.json", "is a FIFO"}, "timeout 60"},
    {"check_scene_is_dev_zero", "check /dev/zero", 1, {"/dev/zero", "is a character device"}, "timeout 60"},
    {"check_scene_is_a_folder", "check @/dir.json", 1, {"@/dir.json", "is a folder"}},
    {"check_scene_is_a_symlink_loop", "check @/loop.json", 1, {"@/loop.json", "symlink loop"}},
    {"check_meshes_and_csv_not_regular", "check @/special_refs.json", 1,
     {"/spectra/grey/file: cannot open spectrum file \"fifo.csv\": it is a FIFO", "/shapes/1/file: cannot open mesh file \"fifo.obj\": it is a FIFO",
      "/shapes/2/file: cannot open mesh file \"zero.obj\": it is a character device", "/shapes/3/file: cannot open mesh file \"dir.obj\": it is a folder"}, "timeout 60"},
    {"observer_is_a_fifo", "view @/solution.vtp -o @/a.exr --observer @/fifo.json", 1, {"@/fifo.json", "cannot open observer file", "FIFO"}, "timeout 60"},
    {"observer_is_a_folder", "view @/solution.vtp -o @/a.exr --observer @/dir.json", 1, {"@/dir.json", "cannot open observer file", "folder"}},
    {"observer_is_a_symlink_loop", "probe @/solution.vtp --direction 1,0,0 --observer @/loop.json", 1, {"@/loop.json", "symlink loop"}},
    {"path_is_a_fifo", "fly -q @/solution.vtp @/fifo.json -o @/fly", 1, {"@/fifo.json", "cannot open path file", "FIFO"}, "timeout 60"},
    {"path_is_dev_zero", "fly -q @/solution.vtp /dev/zero -o @/fly", 1, {"/dev/zero", "character device"}, "timeout 60"},
    {"solution_is_a_fifo", "view @/fifo.vtp -o @/a.exr", 1, {"@/fifo.vtp", "FIFO"}, "timeout 60"},
    {"path_frame_count_ten_million", "fly -q @/solution.vtp @/fly/ten_million.json -o @/fly --frames 0:1", 1, {"ten_million.json:/frames/count", "1e+05"}},
    // class 5: several outputs, all or none
    {"view_second_image_folder_missing", "view -q @/solution.vtp --size 8x6 -o @/first.png -o @/nowhere/second.exr", 1, {"@/nowhere"}},
    {"view_fields_folder_missing", "view -q @/solution.vtp --size 8x6 -o @/first.png --fields @/nowhere/f.vtp", 1, {"@/nowhere"}},
    // class 6: located errors, usage errors exit 2, one validation for file and command line
    {"fly_hyperbolic_reaches_beta_one", "fly -q @/solution.vtp @/fly/hyperbolic.json -o @/fly", 1, {"hyperbolic.json:/worldline", "frame 1 of 12"}},
    {"fly_velocity_along_up", "fly -q @/solution.vtp @/fly/along_up.json -o @/fly", 1, {"along_up.json:/camera/up", "frame 0"}},
    {"fly_keyframes_through_look_at", "fly -q @/solution.vtp @/fly/through_look_at.json -o @/fly", 1, {"through_look_at.json:/camera/look_at_m", "frame 5 of 11"}},
    {"fly_frames_empty", "fly -q @/solution.vtp @/fly/p12.json -o @/fly --frames 3:3", 2, {"--frames", "empty"}},
    {"path_duplicate_key", "fly -q @/solution.vtp @/fly/dup.json -o @/fly", 1, {"dup.json:/worldline/beta", "duplicate key"}},
    {"view_forward_along_up", "view @/solution.vtp -o @/a.exr --forward 0,1,0", 2, {"--forward", "parallel"}},
    {"view_forward_and_up_parallel", "view @/solution.vtp -o @/a.exr --forward 0,1,0 --up 0,2,0", 2, {"--up", "parallel"}},
    {"view_up_zero", "view @/solution.vtp -o @/a.exr --up 0,0,0", 2, {"--up", "zero"}},
    {"view_forward_zero", "view @/solution.vtp -o @/a.exr --forward 0,0,0", 2, {"--forward", "zero"}},
    {"view_look_at_the_position", "view @/solution.vtp -o @/a.exr --position 0,0,0.5 --look-at 0,0,0.5", 2, {"--look-at", "differ"}},
    {"observer_forward_along_up", "view @/solution.vtp -o @/a.exr --observer @/obs_parallel.json", 1, {"obs_parallel.json:/forward", "parallel"}},
    {"observer_duplicate_key", "view @/solution.vtp -o @/a.exr --observer @/obs_dup.json", 1, {"obs_dup.json:/seed", "duplicate key"}},
    {"view_seed_negative", "view @/solution.vtp -o @/a.exr --seed -1", 2, {"--seed", "0..18446744073709551615"}},
    {"view_seed_past_64_bits", "view @/solution.vtp -o @/a.exr --seed 18446744073709551616", 2, {"--seed", "0..18446744073709551615"}},
    {"fly_seed_negative", "fly -q @/solution.vtp @/fly/p12.json -o @/fly --seed -1", 2, {"--seed"}},
    {"view_sky_value_inf", "view @/solution.vtp -o @/a.exr --sky uniform --sky-value inf", 2, {"--sky-value", "finite"}},
    {"view_sky_temperature_zero", "view @/solution.vtp -o @/a.exr --sky blackbody --sky-value 0", 2, {"--sky-value", "> 0 K"}},
    {"view_exposure_inf", "view @/solution.vtp -o @/a.png --exposure 1e999", 2, {"--exposure"}},
    {"solve_tolerance_inf", "solve @/scene.json -o @/out.vtp --tolerance inf", 2, {"--tolerance"}},
    {"fly_fps_inf", "fly -q @/solution.vtp @/fly/p12.json -o @/fly --mp4 --fps 1e999", 2, {"--fps"}},
};

class BadInput : public Catalogue, public testing::WithParamInterface<BadCase> {};

TEST_P(BadInput, FailsCleanlyAndLeavesEverythingAsItWas) {
  const BadCase& c = GetParam();
  const fs::path& dir = folder->path;
  const auto before = snapshot(dir);
  const CliRun r = run_relrad(expand(c.arguments, dir), c.env);
  SCOPED_TRACE(r.output);
  EXPECT_EQ(r.exit_code, c.exit_code);
  for (const char* part : c.message)
    EXPECT_NE(r.output.find(expand(part, dir)), std::string::npos) << "missing: " << expand(part, dir);
  for (const char* crash : {"Sanitizer", "terminate called", "Segmentation", "Aborted"})
    EXPECT_EQ(r.output.find(crash), std::string::npos) << crash;
  const auto after = snapshot(dir);
  EXPECT_EQ(before == after, true) << "files before:\n" << names(before) << "after:\n" << names(after);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, testing::ValuesIn(cases),
                         [](const auto& info) { return std::string(info.param.name); });

// Every scene of tests/scenes/bad fails `solve` with exit 1, names itself, and writes nothing.
TEST_F(Catalogue, EveryBadSceneFailsSolveWithoutOutput) {
  const fs::path bad = fs::path(RELRAD_SOURCE_DIR) / "tests/scenes/bad";
  const auto sources = snapshot(bad);
  const auto before = snapshot(folder->path);
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(bad)) {
    if (entry.path().extension() != ".json") continue;
    ++scenes;
    const CliRun r = run_relrad("solve -q " + entry.path().string() + " -o " +
                                (folder->path / "out.vtp").string());
    SCOPED_TRACE(entry.path().filename().string() + "\n" + r.output);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("Error: "), std::string::npos);
    // The scene, or the mesh or CSV file the error is in.
    EXPECT_NE(r.output.find(bad.string()), std::string::npos);
    EXPECT_FALSE(fs::exists(folder->path / "out.vtp"));
  }
  EXPECT_GE(scenes, 15);
  EXPECT_EQ(snapshot(bad) == sources, true) << "a bad scene's files changed";
  EXPECT_EQ(snapshot(folder->path) == before, true) << names(snapshot(folder->path));
}

// No emitter: a warning, and a valid black result (exactly 0 everywhere, not NaN), which view
// renders.
TEST_F(Catalogue, SceneWithoutEmitterSolvesToBlackWithAWarning) {
  const fs::path& dir = folder->path;
  const fs::path out = dir / "dark_out" / "dark.vtp";
  fs::create_directories(out.parent_path());
  const CliRun r = run_relrad("solve " + (dir / "dark.json").string() + " -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Warning: " + (dir / "dark.json").string() +
                          ":/materials: no shape has an emitting material: the result will be black"),
            std::string::npos)
      << r.output;
  const Solution s = read_solution(out);
  ASSERT_GT(s.reflected.size(), 0);
  EXPECT_TRUE((s.reflected.array() == 0.0f).all());
  EXPECT_TRUE((s.emitted.array() == 0.0f).all());
  EXPECT_TRUE((s.vertex_reflected.array() == 0.0f).all());
  const CliRun v = run_relrad("view -q " + out.string() + " -o " + (out.parent_path() / "dark.exr").string() +
                              " -o " + (out.parent_path() / "dark.png").string() + " --size 16x12");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_TRUE(fs::exists(out.parent_path() / "dark.exr"));
  EXPECT_TRUE(fs::exists(out.parent_path() / "dark.png"));
  fs::remove_all(out.parent_path());
}

// A non-manifold mesh (three triangles on one edge) is usable: the face that cannot be joined is
// kept unconnected, with a warning naming the surface; solve succeeds.
TEST_F(Catalogue, NonManifoldMeshIsAWarningNamingTheSurface) {
  const fs::path dir = folder->path / "nonmanifold";
  fs::create_directories(dir);
  fs::copy_file(fs::path(RELRAD_SOURCE_DIR) / "tests/scenes/bad/meshes/nonmanifold.obj",
                dir / "book.obj");
  write_bytes(dir / "scene.json", R"({"format_version": 1,
      "materials": {"m": {"reflectance": 0.5, "emission": 1}},
      "shapes": [{"type": "mesh", "name": "book", "file": "book.obj", "material": "m"}]})");
  const CliRun c = run_relrad("check " + (dir / "scene.json").string());
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("surface 'book:default': 1 non-manifold or inconsistently wound face(s) "
                          "kept unconnected"),
            std::string::npos)
      << c.output;
  const CliRun s = run_relrad("solve -q " + (dir / "scene.json").string() + " -o " +
                              (dir / "book.vtp").string());
  EXPECT_EQ(s.exit_code, 0) << s.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace relrad
