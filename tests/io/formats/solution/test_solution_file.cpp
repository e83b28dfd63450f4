// The solution file: C++ round trip, an independent reader (Debian's python3-vtk9), damaged and
// foreign files, and atomic writing.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkCellArray.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "io/guards/atomic_file.hpp"
#include "io/diagnostics.hpp"
#include "io/formats/scene/scene_reader.hpp"
#include "io/formats/solution/solution_file.hpp"
#include "view/tonemap.hpp"
#include "mesh/primitives.hpp"
#include "radiosity/cie.hpp"
#include "radiosity/solver.hpp"
#include "formats/solution/test_vtk_rewrite.hpp"

namespace relrad {
namespace {

namespace fs = std::filesystem;

/// A fresh, empty folder under the system temporary folder, removed with the object.
struct TestFolder {
  explicit TestFolder(const std::string& name)
      : path(fs::temp_directory_path() /
             ("relrad_solution_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TestFolder() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  operator const fs::path&() const { return path; }
  fs::path path;
};

std::vector<std::string> folder_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A small hand-made solution: a closed box (tabulated reflectance) with a blackbody lamp panel
/// and an sRGB-coloured panel inside, on a 16-bin grid; arrays are deterministic pseudo-random
/// values (the file must carry any values, not only physical ones).
Solution make_solution(unsigned seed = 7) {
  Solution s;
  Material walls{"walls", Spectrum::tabulated({380, 500, 600, 720}, {0.2, 0.5, 0.7, 0.6},
                                              Extension::Clamp), std::nullopt};
  Material lamp{"lamp", Spectrum::uniform(0.25), Spectrum::blackbody(3200.0, 2.5e-3)};
  Material panel{"panel", Spectrum::srgb(0.8, 0.3, 0.1, Extension::Zero).scaled(0.9),
                 std::nullopt};
  s.scene.materials = {walls, lamp, panel};
  std::vector<Surface> surfaces;
  surfaces.push_back({"box", make_box({0, 0, 0}, {1, 1, 1}, true), 0, 0.25});
  surfaces.push_back(
      {"lamp", make_rectangle({0.4, 0.4, 0.99}, {0.2, 0, 0}, {0, -0.2, 0}), 1, 0.1});
  surfaces.push_back({"panel", make_rectangle({0.1, 0.1, 0.3}, {0.3, 0, 0}, {0, 0.3, 0.1}), 2, 0});
  s.scene.mesh = build_patch_mesh(surfaces, s.scene.meshing);
  s.scene.grid = WavelengthGrid::for_max_beta(0.5, 16);
  s.scene.max_beta = 0.5;
  s.scene.source_file = "scenes/box.json";
  s.scene.source_hash = "sha256:0123abcd";
  s.scene.warnings = {"walls: reflectance clamped below 380 nm", ""};

  const int faces = s.scene.mesh.face_count(), bins = s.scene.grid.bins();
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> value(0.0f, 3.0f);
  s.reflected.resize(faces, bins);
  s.emitted = Eigen::MatrixXf::Zero(faces, bins);
  s.vertex_reflected.resize(s.scene.mesh.vertex_count(), bins);
  for (int f = 0; f < faces; ++f)
    for (int b = 0; b < bins; ++b) {
      s.reflected(f, b) = value(random);
      const Material& m = s.scene.materials[s.scene.mesh.material(f)];
      if (m.emission)
        s.emitted(f, b) = static_cast<float>(
            M_PI * m.emission->average(s.scene.grid.lower_nm(b), s.scene.grid.upper_nm(b)));
    }
  for (int v = 0; v < s.vertex_reflected.rows(); ++v)
    for (int b = 0; b < bins; ++b) s.vertex_reflected(v, b) = value(random);

  SolverReport& r = s.report;
  r.method = "hierarchical radiosity with clustering";
  r.iterations = 17;
  r.residual = 3.25e-4;
  r.tolerance = 1e-3;
  r.max_iterations = 100;
  r.stop_reason = "converged";
  r.links = 123456;
  r.rays = 9876543210LL;
  r.form_factor_seconds = 0.5;
  r.visibility_seconds = 0.375;
  r.solve_seconds = 0.25;
  r.total_seconds = 0.875;
  r.peak_memory_mb = 42.5;
  r.threads = 2;
  r.seed = 0xFEDCBA9876543210ull;  // more bits than a double holds
  r.emitted_w = 12.5;
  r.absorbed_w = 12.25;
  r.escaped_w = 0.125;
  r.absorbed_back_w = 0.0625;
  return s;
}

bool same_floats(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

void expect_same_spectrum(const Spectrum& a, const Spectrum& b, const std::string& what) {
  EXPECT_EQ(a.kind(), b.kind()) << what;
  EXPECT_EQ(a.extension(), b.extension()) << what;
  // Identical at every wavelength, inside and outside the data, so extension is covered too.
  for (int i = 0; i <= 4000; ++i) {
    const double nm = 150.0 + 0.3 * i;
    ASSERT_EQ(a(nm), b(nm)) << what << " at " << nm << " nm";
  }
}

TEST(SolutionFile, RoundTripIsExact) {
  const TestFolder folder("roundtrip");
  const fs::path& dir = folder.path;
  const Solution s = make_solution();
  ASSERT_GT(s.scene.mesh.face_count(), 50);
  write_solution(dir / "s.vtp", s);
  const Solution r = read_solution(dir / "s.vtp");

  const PatchMesh &a = s.scene.mesh, &b = r.scene.mesh;
  ASSERT_EQ(a.face_count(), b.face_count());
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  EXPECT_EQ(a.surface_names(), b.surface_names());
  for (int f = 0; f < a.face_count(); ++f) {
    ASSERT_EQ(a.triangle(f), b.triangle(f)) << "face " << f;
    ASSERT_EQ(a.material(f), b.material(f));
    ASSERT_EQ(a.surface(f), b.surface(f));
    ASSERT_EQ(a.area(f), b.area(f));
    ASSERT_EQ(a.normal(f), b.normal(f));
  }
  for (int v = 0; v < a.vertex_count(); ++v) ASSERT_EQ(a.point(v), b.point(v)) << "vertex " << v;
  EXPECT_EQ(a.total_area(), b.total_area());

  EXPECT_TRUE(same_floats(s.reflected, r.reflected));
  EXPECT_TRUE(same_floats(s.emitted, r.emitted));
  EXPECT_TRUE(same_floats(s.vertex_reflected, r.vertex_reflected));
  EXPECT_EQ(s.scene.grid.edges_nm(), r.scene.grid.edges_nm());
  EXPECT_EQ(s.scene.max_beta, r.scene.max_beta);
  EXPECT_EQ(s.scene.source_file, r.scene.source_file);
  EXPECT_EQ(s.scene.source_hash, r.scene.source_hash);
  EXPECT_EQ(s.scene.warnings, r.scene.warnings);
  EXPECT_EQ(s.scene.meshing.warnings, r.scene.meshing.warnings);
  EXPECT_EQ(s.scene.meshing.edge_median_m, r.scene.meshing.edge_median_m);
  EXPECT_EQ(s.scene.meshing.edge_within_target, r.scene.meshing.edge_within_target);

  ASSERT_EQ(s.scene.materials.size(), r.scene.materials.size());
  for (std::size_t i = 0; i < s.scene.materials.size(); ++i) {
    const Material &m = s.scene.materials[i], &n = r.scene.materials[i];
    EXPECT_EQ(m.name, n.name);
    expect_same_spectrum(m.reflectance, n.reflectance, m.name + ".reflectance");
    ASSERT_EQ(m.emission.has_value(), n.emission.has_value()) << m.name;
    if (m.emission) expect_same_spectrum(*m.emission, *n.emission, m.name + ".emission");
  }

  const SolverReport &p = s.report, &q = r.report;
  EXPECT_EQ(p.method, q.method);
  EXPECT_EQ(p.stop_reason, q.stop_reason);
  EXPECT_EQ(p.iterations, q.iterations);
  EXPECT_EQ(p.max_iterations, q.max_iterations);
  EXPECT_EQ(p.residual, q.residual);
  EXPECT_EQ(p.tolerance, q.tolerance);
  EXPECT_EQ(p.links, q.links);
  EXPECT_EQ(p.rays, q.rays);
  EXPECT_EQ(p.threads, q.threads);
  EXPECT_EQ(p.seed, q.seed);  // 64 bits: more than a double holds
  EXPECT_EQ(p.form_factor_seconds, q.form_factor_seconds);
  EXPECT_EQ(p.visibility_seconds, q.visibility_seconds);
  EXPECT_EQ(p.solve_seconds, q.solve_seconds);
  EXPECT_EQ(p.total_seconds, q.total_seconds);
  EXPECT_EQ(p.peak_memory_mb, q.peak_memory_mb);
  EXPECT_EQ(p.emitted_w, q.emitted_w);
  EXPECT_EQ(p.absorbed_w, q.absorbed_w);
  EXPECT_EQ(p.escaped_w, q.escaped_w);
  EXPECT_EQ(p.absorbed_back_w, q.absorbed_back_w);
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"s.vtp"});  // no temporary left
}


// ---- The independent reader: Debian's python3-vtk9 -------------------------------------------

constexpr const char* system_python = "/usr/bin/python3";

bool python_has_vtk() {
  const std::string command =
      std::string(system_python) + " -c 'import vtkmodules.vtkIOXML' > /dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

/// stdout of command; status gets its exit status.
std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  status = ::pclose(pipe);
  return out;
}

std::vector<std::string> expected_bin_names(const WavelengthGrid& grid) {
  std::vector<std::string> names;
  for (int b = 0; b < grid.bins(); ++b) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1fnm", grid.center_nm(b));
    names.push_back(text);
  }
  return names;
}

/// Row r of a matrix as doubles, as the Python reader prints it.
std::vector<double> row(const Eigen::MatrixXf& m, int r) {
  std::vector<double> v;
  for (int c = 0; c < m.cols(); ++c) v.push_back(m(r, c));
  return v;
}

TEST(SolutionFile, SubdividedElementsComeBackWithTheirPatches) {
  // A solve that splits every element once: the file's cells are the elements, and each keeps
  // the index of the input patch it lies in (cell array "patch"), through a write and a read.
  const TestFolder folder("subdivided");
  Diagnostics diagnostics;
  Scene scene = load_scene_text(R"({"format_version": 1, "wavelengths": {"bins": 2},
      "meshing": {"patch_size": 0.5},
      "materials": {"wall": {"reflectance": 0.5}, "lamp": {"reflectance": 0, "emission": 1}},
      "shapes": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1], "inward": true, "material": "wall"},
                 {"type": "rectangle", "corner": [0.4, 0.99, 0.4], "u": [0, 0, 0.2], "v": [0.2, 0, 0],
                  "material": "lamp"}]})",
                                "box.json", folder.path, diagnostics);
  const int patches = scene.mesh.face_count();
  SolverOptions options;
  options.refine_rounds = 1;
  options.element_epsilon = -1.0;  // split every element
  const Solution s = solve_radiosity(std::move(scene), options);
  ASSERT_EQ(s.scene.mesh.face_count(), 4 * patches);
  write_solution(folder.path / "s.vtp", s);
  const Solution r = read_solution(folder.path / "s.vtp");
  ASSERT_EQ(r.scene.mesh.face_count(), 4 * patches);
  std::vector<int> children(patches, 0);
  for (int f = 0; f < r.scene.mesh.face_count(); ++f) {
    ASSERT_EQ(r.scene.mesh.patch(f), s.scene.mesh.patch(f)) << "cell " << f;
    ASSERT_EQ(r.scene.mesh.triangle(f), s.scene.mesh.triangle(f)) << "cell " << f;
    ++children[r.scene.mesh.patch(f)];
  }
  for (int p = 0; p < patches; ++p) EXPECT_EQ(children[p], 4) << "patch " << p;
}

TEST(SolutionFile, IndependentPythonReaderSeesTheLayout) {
  if (!python_has_vtk())
    GTEST_SKIP() << system_python << " cannot import vtk (install Debian's python3-vtk9)";
  const TestFolder folder("python");
  const fs::path& dir = folder.path;
  const Solution s = make_solution();
  write_solution(dir / "s.vtp", s);
  int status = -1;
  const std::string out = run(std::string(system_python) + " " RELRAD_SOURCE_DIR
                              "/tests/io/formats/solution/read_solution.py " + (dir / "s.vtp").string(), status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  const PatchMesh& mesh = s.scene.mesh;
  const int faces = mesh.face_count(), bins = s.scene.grid.bins();

  EXPECT_EQ(j["points"], mesh.vertex_count());
  EXPECT_EQ(j["cells"], faces);
  EXPECT_EQ(j["points_type"], "double");
  EXPECT_EQ(j["cell_sizes"], std::vector<int>{3});
  const Eigen::Vector3d p0 = mesh.point(0);
  EXPECT_EQ(j["first_point"].get<std::vector<double>>(), std::vector<double>(p0.data(), p0.data() + 3));
  const std::array<int, 3> t0 = mesh.triangle(0);
  EXPECT_EQ(j["first_triangle"].get<std::vector<int>>(), std::vector<int>(t0.begin(), t0.end()));

  const std::vector<std::string> bin_names = expected_bin_names(s.scene.grid);
  for (const char* name : {"radiosity", "reflected", "emission", "reflectance"}) {
    const nlohmann::json& a = j["cell_arrays"][name];
    EXPECT_EQ(a["type"], "float") << name;
    EXPECT_EQ(a["components"], bins) << name;
    EXPECT_EQ(a["tuples"], faces) << name;
    EXPECT_EQ(a["component_names"], bin_names) << name;
  }
  const nlohmann::json& cells = j["cell_arrays"];
  EXPECT_EQ(cells["luminance"]["components"], 1);
  EXPECT_EQ(cells["srgb"]["components"], 3);
  EXPECT_EQ(cells["srgb"]["component_names"], (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(cells["material"]["type"], "int");
  EXPECT_EQ(cells["surface"]["type"], "int");
  EXPECT_EQ(cells["area"]["type"], "double");
  EXPECT_EQ(cells["normal"]["components"], 3);
  const nlohmann::json& point_reflected = j["point_arrays"]["reflected"];
  EXPECT_EQ(point_reflected["components"], bins);
  EXPECT_EQ(point_reflected["tuples"], mesh.vertex_count());
  EXPECT_EQ(point_reflected["component_names"], bin_names);

  const nlohmann::json& field = j["field"];
  EXPECT_EQ(field["bin_edges_nm"]["values"].get<std::vector<double>>(), s.scene.grid.edges_nm());
  EXPECT_EQ(field["relrad_format_version"]["values"][0], solution_format_version);
  EXPECT_EQ(field["relrad_version"]["values"][0], RELRAD_VERSION);
  EXPECT_EQ(field["max_beta"]["values"][0], s.scene.max_beta);
  EXPECT_EQ(field["materials"]["values"], (std::vector<std::string>{"walls", "lamp", "panel"}));
  EXPECT_EQ(field["material_emission"]["values"][0], "null");
  EXPECT_EQ(field["solver_seed"]["values"][0].get<unsigned long long>(), s.report.seed);
  EXPECT_EQ(field["solver_stop_reason"]["values"][0], "converged");
  EXPECT_EQ(field["scene_file"]["values"][0], s.scene.source_file);
  EXPECT_EQ(field["scene_hash"]["values"][0], s.scene.source_hash);
  EXPECT_EQ(field["surface_names"]["values"], mesh.surface_names());
  // walls.reflectance, lamp.reflectance, lamp.emission, panel.reflectance
  EXPECT_EQ(field["extension_policies"]["values"].size(), 4u);
  std::vector<std::string> units;
  for (const SolutionArrayUnit& u : solution_array_units())
    units.push_back(std::string(u.name) + " (" + u.location + "): " + u.unit);
  EXPECT_EQ(field["units"]["values"], units);
  EXPECT_NE(units[0].find("radiosity (cell): W m^-2 nm^-1"), std::string::npos);

  // Values as another reader sees them: bit-identical floats (printed in round-trip form).
  const nlohmann::json& v = j["values"];
  const Eigen::MatrixXf total = s.emitted + s.reflected;
  for (int r : {0, (faces - 1) / 2, faces - 1}) {
    const std::string k = std::to_string(r);
    EXPECT_EQ(v["cell/radiosity"][k].get<std::vector<double>>(), row(total, r)) << r;
    EXPECT_EQ(v["cell/reflected"][k].get<std::vector<double>>(), row(s.reflected, r)) << r;
    EXPECT_EQ(v["cell/emission"][k].get<std::vector<double>>(), row(s.emitted, r)) << r;
    const Spectrum& rho = s.scene.materials[mesh.material(r)].reflectance;
    for (int b = 0; b < bins; ++b)
      EXPECT_EQ(v["cell/reflectance"][k][b].get<double>(),
                static_cast<float>(rho.average(s.scene.grid.lower_nm(b), s.scene.grid.upper_nm(b))));
  }
  for (int r : {0, mesh.vertex_count() - 1})
    EXPECT_EQ(v["point/reflected"][std::to_string(r)].get<std::vector<double>>(),
              row(s.vertex_reflected, r));
  for (int f = 0; f < faces; ++f) {
    const std::string k = std::to_string(f);
    ASSERT_EQ(v["cell/material"][k][0], mesh.material(f));
    ASSERT_EQ(v["cell/surface"][k][0], mesh.surface(f));
    ASSERT_EQ(v["cell/area"][k][0].get<double>(), mesh.area(f));
    const Eigen::Vector3d n(v["cell/normal"][k][0], v["cell/normal"][k][1], v["cell/normal"][k][2]);
    ASSERT_EQ(n, mesh.normal(f));
    // srgb is on the luminance scale: its Y is the luminance. Float32 rounding of each of R, G,
    // B (relative 2^-24 each) bounds the difference by a few FLT_EPSILON x (|R| + |G| + |B|).
    const Eigen::Vector3d rgb(v["cell/srgb"][k][0], v["cell/srgb"][k][1], v["cell/srgb"][k][2]);
    const double y = v["cell/luminance"][k][0];
    EXPECT_GT(y, 0.0);
    EXPECT_NEAR(linear_srgb_to_xyz(rgb).y(), y, 4 * FLT_EPSILON * rgb.cwiseAbs().sum()) << f;
  }
}

// ---- Luminance: physics of the derived arrays, read back by VTK in C++ -----------------------

std::vector<float> read_cell_floats(const fs::path& file, const char* name) {
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkFloatArray* a = vtkFloatArray::SafeDownCast(reader->GetOutput()->GetCellData()->GetArray(name));
  if (!a) return {};
  return std::vector<float>(a->GetPointer(0), a->GetPointer(0) + a->GetNumberOfValues());
}

TEST(SolutionFile, LuminanceUsesBinsForReflectedAndExactSpectrumForEmission) {
  const TestFolder folder("luminance");
  const fs::path& dir = folder.path;
  Solution s = make_solution();
  // Reflected: the same c W m^-2 nm^-1 in every bin (the grid covers 360-830 nm), none on lamps.
  // Binned emission deliberately zero: luminance must come from the lamp's exact spectrum.
  const float c = 0.75f;
  s.emitted.setZero();
  for (int f = 0; f < s.scene.mesh.face_count(); ++f)
    s.reflected.row(f).setConstant(s.scene.materials[s.scene.mesh.material(f)].emission ? 0 : c);
  write_solution(dir / "s.vtp", s);
  const std::vector<float> y = read_cell_floats(dir / "s.vtp", "luminance");
  ASSERT_EQ(y.size(), static_cast<std::size_t>(s.scene.mesh.face_count()));
  // Radiance c / pi flat over the CIE range: Y = 683 c / pi x 106.857 nm (integral of ybar,
  // physics.md, 6 digits: relative 1e-5), stored as float (relative 6e-8).
  const double flat = luminous_efficacy * c / M_PI * 106.857;
  const double lamp = spectrum_luminance(*s.scene.materials[1].emission);
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    if (s.scene.mesh.material(f) == 1)
      EXPECT_NEAR(y[f], lamp, 1e-6 * lamp) << f;  // float rounding only
    else
      EXPECT_NEAR(y[f], flat, 1e-5 * flat) << f;
  }

  // reflected_luminance leaves the lamps' emission out: they reflect nothing here.
  const std::vector<float> reflected = read_cell_floats(dir / "s.vtp", "reflected_luminance");
  ASSERT_EQ(reflected.size(), y.size());
  for (int f = 0; f < s.scene.mesh.face_count(); ++f)
    EXPECT_NEAR(reflected[f], s.scene.mesh.material(f) == 1 ? 0.0 : flat, 1e-5 * flat) << f;

  // display_exposure puts the area-weighted log-average luminance at 0.18 (float luminances
  // read back: relative 1e-6); display_srgb is each cell's colour at that exposure.
  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName((dir / "s.vtp").c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  double log_sum = 0.0, area = 0.0;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    log_sum += s.scene.mesh.area(f) * std::log(y[f]);
    area += s.scene.mesh.area(f);
  }
  const double exposure = poly->GetFieldData()->GetArray("display_exposure")->GetComponent(0, 0);
  EXPECT_NEAR(exposure, 0.18 / std::exp(log_sum / area), 1e-6 * exposure);
  vtkUnsignedCharArray* display =
      vtkUnsignedCharArray::SafeDownCast(poly->GetCellData()->GetArray("display_srgb"));
  ASSERT_TRUE(display);
  ASSERT_EQ(display->GetNumberOfComponents(), 3);
  EXPECT_STREQ(display->GetComponentName(0), "R");
  EXPECT_STREQ(poly->GetCellData()->GetScalars()->GetName(), "reflected_luminance");
  ToneSettings tone;
  tone.exposure = exposure;
  const std::vector<float> rgb = read_cell_floats(dir / "s.vtp", "srgb");
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    const Eigen::Vector3d xyz =
        linear_srgb_to_xyz(Eigen::Vector3d(rgb[3 * f], rgb[3 * f + 1], rgb[3 * f + 2]));
    const std::array<std::uint8_t, 3> expected = display_srgb(xyz, tone);
    for (int c = 0; c < 3; ++c)  // xyz from float srgb: one 8-bit level at most
      EXPECT_NEAR(display->GetComponent(f, c), expected[c], 1.0) << f << " " << c;
  }
}

// ---- Damaged and foreign files -----------------------------------------------------------------

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

/// read_solution(file) must throw InputError naming the file and containing what, and VTK must
/// not have printed anything.
void expect_input_error(const fs::path& file, const std::string& what) {
  testing::internal::CaptureStderr();
  std::string message;
  try {
    read_solution(file);
    ADD_FAILURE() << file << " was read without error";
  } catch (const InputError& e) {
    message = e.what();
  }
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << "expected \"" << what << "\" in: " << message;
  EXPECT_EQ(printed, "") << "VTK printed while reading " << file;
}

TEST(SolutionFile, DamagedFilesGiveInputErrors) {
  const TestFolder folder("damaged");
  const fs::path& dir = folder.path;
  write_solution(dir / "good.vtp", make_solution());
  const std::string good = read_bytes(dir / "good.vtp");

  write_bytes(dir / "half.vtp", good.substr(0, good.size() / 2));
  expect_input_error(dir / "half.vtp", "truncated");

  std::string flipped = good;
  for (std::size_t i = good.size() / 2; i < good.size() / 2 + 16; ++i) flipped[i] ^= 0xFF;
  write_bytes(dir / "flipped.vtp", flipped);
  expect_input_error(dir / "flipped.vtp", "corrupted");

  // A flipped bit anywhere in the binary (appended) data must give an InputError or, where VTK
  // does not use the damaged byte (e.g. a high byte of a block count), the very same solution:
  // never a crash, never silently different data.
  const Solution original = read_solution(dir / "good.vtp");
  const std::size_t data = good.find("<AppendedData");
  ASSERT_NE(data, std::string::npos);
  const std::size_t begin = good.find('_', data) + 1, end = good.rfind("</AppendedData>");
  // 40 positions spread over the data, and every byte of the first arrays' block headers (block
  // count, block size, last block size, compressed size: 4 x 8 bytes each).
  std::vector<std::size_t> positions;
  for (int k = 0; k < 40; ++k) positions.push_back(begin + (end - begin) * k / 40 + 3);
  for (std::size_t i = 0; i < 96; ++i) positions.push_back(begin + i);
  int errors = 0;
  for (const std::size_t at : positions) {
    std::string bad = good;
    bad[at] ^= 0x10;
    write_bytes(dir / "bad.vtp", bad);
    SCOPED_TRACE("byte " + std::to_string(at));
    testing::internal::CaptureStderr();
    try {
      const Solution r = read_solution(dir / "bad.vtp");
      EXPECT_TRUE(same_floats(r.reflected, original.reflected));
      EXPECT_TRUE(same_floats(r.emitted, original.emitted));
      EXPECT_TRUE(same_floats(r.vertex_reflected, original.vertex_reflected));
      EXPECT_EQ(r.scene.grid.edges_nm(), original.scene.grid.edges_nm());
      EXPECT_EQ(r.scene.materials.size(), original.scene.materials.size());
    } catch (const InputError& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find((dir / "bad.vtp").string()), std::string::npos);
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  }
  // Most flips land in compressed data, where zlib's Adler-32 check catches every one.
  EXPECT_GT(errors, static_cast<int>(positions.size()) / 2);

  write_bytes(dir / "text.vtp", "this is not a VTK file\n");
  expect_input_error(dir / "text.vtp", "not a VTK XML file");
  write_bytes(dir / "empty.vtp", "");
  expect_input_error(dir / "empty.vtp", "empty");
  expect_input_error(dir / "missing.vtp", "does not exist");
  expect_input_error(dir, "not a regular file");

  // A valid PolyData file from another program: one triangle, no relrad fields.
  auto foreign = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  for (double x : {0.0, 1.0, 2.0}) points->InsertNextPoint(x, x * x, 0.0);
  auto triangles = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType ids[3] = {0, 1, 2};
  triangles->InsertNextCell(3, ids);
  foreign->SetPoints(points);
  foreign->SetPolys(triangles);
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  writer->SetInputData(foreign);
  writer->SetFileName((dir / "foreign.vtp").c_str());
  ASSERT_EQ(writer->Write(), 1);
  expect_input_error(dir / "foreign.vtp", "not a relrad solution file");
}

using test::rewrite_solution;

TEST(SolutionFile, WrongContentsGiveInputErrors) {
  const TestFolder folder("contents");
  const fs::path& dir = folder.path;
  const fs::path good = dir / "good.vtp";
  write_solution(good, make_solution());

  rewrite_solution(good, dir / "v2.vtp", [](vtkPolyData* p) {
    vtkDoubleArray::SafeDownCast(p->GetFieldData()->GetAbstractArray("relrad_format_version"))
        ->SetValue(0, 2.0);
  });
  expect_input_error(dir / "v2.vtp", "format version 2");
  expect_input_error(dir / "v2.vtp", "reads version 1");

  rewrite_solution(good, dir / "no_reflected.vtp",
          [](vtkPolyData* p) { p->GetCellData()->RemoveArray("reflected"); });
  expect_input_error(dir / "no_reflected.vtp", "cell data/reflected: missing");

  rewrite_solution(good, dir / "short_emission.vtp", [](vtkPolyData* p) {
    auto a = vtkSmartPointer<vtkFloatArray>::New();
    a->SetName("emission");
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(p->GetNumberOfCells());
    a->Fill(0.0);
    p->GetCellData()->AddArray(a);  // replaces the array of the same name
  });
  expect_input_error(dir / "short_emission.vtp", "cell data/emission: has");

  rewrite_solution(good, dir / "bad_patch.vtp", [](vtkPolyData* p) {
    vtkIntArray::SafeDownCast(p->GetCellData()->GetAbstractArray("patch"))
        ->SetValue(3, static_cast<int>(p->GetNumberOfCells()));
  });
  expect_input_error(dir / "bad_patch.vtp", "cell data/patch: cell 3 names patch");

  rewrite_solution(good, dir / "no_patch.vtp",
                   [](vtkPolyData* p) { p->GetCellData()->RemoveArray("patch"); });
  EXPECT_EQ(read_solution(dir / "no_patch.vtp").scene.mesh.patch(7), 7)
      << "a file without patches (written before them): every element its own patch";

  rewrite_solution(good, dir / "two.vtp", [](vtkPolyData* p) {
    p->GetCellData()->RemoveArray("luminance");
    p->GetFieldData()->RemoveArray("bin_edges_nm");
  });
  try {
    read_solution(dir / "two.vtp");
    ADD_FAILURE() << "read without error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bin_edges_nm"), std::string::npos) << e.what();
  }

  // Re-saved by a program with VTK's default encoding (base64) or as inline text: refused (VTK
  // 9.1 allocates what such data declare before checking it), with the way out in the message.
  for (const bool ascii : {false, true}) {
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    reader->SetFileName(good.c_str());
    reader->Update();
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->SetInputData(reader->GetOutput());
    if (ascii) writer->SetDataModeToAscii();
    const fs::path out = dir / (ascii ? "ascii.vtp" : "base64.vtp");
    writer->SetFileName(out.c_str());
    ASSERT_EQ(writer->Write(), 1);
    expect_input_error(out, "not in raw appended data");
  }

  // A changed value that VTK reads happily: only the content checksum can notice.
  rewrite_solution(good, dir / "edited.vtp", [](vtkPolyData* p) {
    auto* a = vtkFloatArray::SafeDownCast(p->GetCellData()->GetArray("reflected"));
    a->SetComponent(3, 2, a->GetComponent(3, 2) * 1.5 + 1.0);
  });
  expect_input_error(dir / "edited.vtp", "checksum");
}

// ---- Atomic writing --------------------------------------------------------------------------

/// write must throw OutputError whose message contains the file and what.
void expect_output_error(const std::function<void()>& write, const fs::path& file,
                         const std::string& what) {
  try {
    write();
    ADD_FAILURE() << "no error writing " << file;
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, MissingOrUnwritableFolderIsAClearError) {
  const TestFolder folder("atomic_folder");
  const fs::path& dir = folder.path;
  const Solution s = make_solution();
  const fs::path missing = dir / "no_such_folder" / "s.vtp";
  expect_output_error([&] { write_solution(missing, s); }, missing, "does not exist");
  const fs::path under_file = dir / "plain" / "s.vtp";
  write_bytes(dir / "plain", "x");
  expect_output_error([&] { write_solution(under_file, s); }, under_file, "is not a folder");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"plain"});

  // /proc takes no new files even for root, for whom permission bits do not apply.
  const fs::path proc = "/proc/relrad_test_solution.vtp";
  expect_output_error([&] { write_solution(proc, s); }, proc, "cannot create a file");
  if (::geteuid() != 0) {
    fs::create_directory(dir / "read_only");
    fs::permissions(dir / "read_only", fs::perms::owner_read | fs::perms::owner_exec);
    const fs::path ro = dir / "read_only" / "s.vtp";
    expect_output_error([&] { write_solution(ro, s); }, ro, "Permission denied");
    EXPECT_TRUE(fs::is_empty(dir / "read_only"));
    fs::permissions(dir / "read_only", fs::perms::owner_all);
  }
}

TEST(AtomicFile, FailedWriteKeepsTheExistingFileAndLeavesNoTemporary) {
  const TestFolder folder("atomic_fail");
  const fs::path& dir = folder.path;
  const fs::path file = dir / "out.vtp";
  write_bytes(file, "previous contents");
  EXPECT_THROW(write_file_atomically(file,
                                     [](const fs::path& temporary) {
                                       write_bytes(temporary, "partial");
                                       throw std::runtime_error("disk full (simulated)");
                                     }),
               std::runtime_error);
  EXPECT_EQ(read_bytes(file), "previous contents");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"out.vtp"});

  Solution bad = make_solution();
  bad.reflected.conservativeResize(bad.reflected.rows() - 1, Eigen::NoChange);
  EXPECT_THROW(write_solution(file, bad), std::invalid_argument);
  EXPECT_EQ(read_bytes(file), "previous contents");
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"out.vtp"});
}

TEST(AtomicFile, SuccessfulWriteReplacesTheExistingFile) {
  const TestFolder folder("atomic_replace");
  const fs::path& dir = folder.path;
  const fs::path file = dir / "s.vtp";
  write_solution(file, make_solution(1));
  const Solution second = make_solution(2);
  write_solution(file, second);
  EXPECT_TRUE(same_floats(read_solution(file).reflected, second.reflected));
  EXPECT_EQ(folder_entries(dir), std::vector<std::string>{"s.vtp"});
  // A bare file name is written in the current folder.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  EXPECT_NO_THROW(write_solution("bare.vtp", second));
  fs::current_path(cwd);
  EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"bare.vtp", "s.vtp"}));
  // The temporary sits beside the destination, hidden, with the destination's extension.
  const fs::path t = temporary_path_for(file);
  EXPECT_EQ(t.parent_path(), dir);
  EXPECT_EQ(t.extension(), ".vtp");
  EXPECT_EQ(t.filename().string()[0], '.');
}

// Outputs that are inputs: tests/io/guards/test_run_files.cpp.

}  // namespace
}  // namespace relrad
