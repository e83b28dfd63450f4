// Writing the solution file; reading it back is in solution_file_read.cpp. The layout (array
// names, field data and their units) is listed once in solution_array_units().
#include "io/formats/solution/solution_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>

#include "io/formats/solution/solution_file_detail.hpp"
#include "io/formats/vtk/vtk_writer.hpp"
#include "radiosity/cie.hpp"
#include "view/tonemap.hpp"

namespace relrad {

namespace detail {

namespace {

constexpr SolutionArrayUnit units_table[] = {
    {"radiosity", "cell", "W m^-2 nm^-1 (bin average of total radiosity B = emission + reflected)"},
    {"reflected", "cell+point", "W m^-2 nm^-1 (bin average of reflected radiosity)"},
    {"emission", "cell", "W m^-2 nm^-1 (bin average of emitted exitance pi L_e)"},
    {"reflectance", "cell", "1 (bin average)"},
    {"luminance", "cell", "cd m^-2 (rest-frame luminance of the radiance B / pi)"},
    {"reflected_luminance", "cell",
     "cd m^-2 (rest-frame luminance of the reflected radiance only: lamps show the light they "
     "reflect, so the walls' range fills the colour map)"},
    {"srgb", "cell",
     "cd m^-2 (rest-frame linear sRGB, D65, of the radiance B / pi; absolute: the Y it came from "
     "is luminance in cd m^-2)"},
    {"display_srgb", "cell",
     "8-bit sRGB display colour (R, G, B) of the radiance B / pi at display_exposure, clamp "
     "curve: with Map Scalars off ParaView shows it as relrad view --exposure display_exposure "
     "shows it at rest"},
    {"material", "cell", "index into the materials field"},
    {"surface", "cell", "index into the surface_names field"},
    {"patch", "cell",
     "index of the input patch (the meshing's face) the element lies in: elements subdivided "
     "by the solver share their patch's index"},
    {"area", "cell", "m^2"},
    {"normal", "cell", "1 (unit vector, scene frame)"},
    {"Points", "point", "m (scene frame)"},
    {"bin_edges_nm", "field", "nm"},
    {"max_beta", "field", "1 (speed / c)"},
    {"display_exposure", "field",
     "per cd m^-2 (puts the area-weighted log-average of luminance at 0.18, the rule of the "
     "PNGs' automatic exposure)"},
    {"material_emission", "field", "W m^-2 sr^-1 nm^-1 (emitted spectral radiance, JSON)"},
    {"material_reflectance", "field", "1 (JSON)"},
    {"solver_emitted_w", "field", "W (summed over the bins)"},
    {"solver_absorbed_w", "field", "W (summed over the bins)"},
    {"solver_absorbed_back_w", "field", "W (of solver_absorbed_w: on back sides, summed over the bins)"},
    {"solver_escaped_w", "field", "W (summed over the bins)"},
    {"solver_residual", "field", "1 (relative to the emitted power)"},
    {"time_form_factors_s", "field", "s"},
    {"time_visibility_s", "field", "s (shadow rays, part of time_form_factors_s)"},
    {"time_solve_s", "field", "s"},
    {"time_total_s", "field", "s"},
    {"peak_memory_mb", "field", "MB"},
};

}  // namespace

}  // namespace detail

std::span<const SolutionArrayUnit> solution_array_units() { return detail::units_table; }

namespace {

using detail::hex;

using RowMajorMap =
    Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

/// Component names "412.3nm": the bin centres, so ParaView lists one entry per bin.
std::vector<std::string> bin_names(const WavelengthGrid& grid) {
  std::vector<std::string> names;
  for (int b = 0; b < grid.bins(); ++b) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1fnm", grid.center_nm(b));
    names.emplace_back(text);
  }
  return names;
}

vtkSmartPointer<vtkFloatArray> float_array(const char* name, const Eigen::MatrixXf& m,
                                           const std::vector<std::string>& component_names) {
  auto a = vtkSmartPointer<vtkFloatArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(static_cast<int>(m.cols()));
  a->SetNumberOfTuples(m.rows());
  // VTK stores tuple after tuple (row-major); Eigen's matrices are column-major.
  RowMajorMap(a->GetPointer(0), m.rows(), m.cols()) = m;
  for (std::size_t c = 0; c < component_names.size(); ++c)
    a->SetComponentName(static_cast<vtkIdType>(c), component_names[c].c_str());
  return a;
}

void add_number(vtkFieldData* fd, const char* name, double value) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void add_numbers(vtkFieldData* fd, const char* name, const std::vector<double>& values) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  for (double v : values) a->InsertNextValue(v);
  fd->AddArray(a);
}

void add_texts(vtkFieldData* fd, const char* name, const std::vector<std::string>& values) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName(name);
  for (const std::string& v : values) a->InsertNextValue(v);
  fd->AddArray(a);
}

void add_geometry(vtkPolyData* poly, const PatchMesh& mesh) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) points->SetPoint(v, mesh.point(v).data());
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(mesh.face_count(), 3 * mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const std::array<int, 3> t = mesh.triangle(f);
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  poly->SetPoints(points);
  poly->SetPolys(cells);
}

/// Per-patch colour of the radiance B / pi in the rest frame: XYZ (Y in cd m^-2) from the exact
/// emission spectrum (if with_emission) plus the binned reflected part, integrated exactly against the piecewise-
/// linear CIE tables (cie_cumulative) as a piecewise-constant spectrum.
Eigen::MatrixXd patch_xyz(const Solution& s, bool with_emission) {
  const WavelengthGrid& grid = s.scene.grid;
  Eigen::Matrix3Xd weight(3, grid.bins());
  for (int b = 0; b < grid.bins(); ++b)
    weight.col(b) = luminous_efficacy / M_PI *
                    (cie_cumulative(grid.upper_nm(b)) - cie_cumulative(grid.lower_nm(b)));
  std::vector<Eigen::Vector3d> emitted_xyz;
  for (const Material& m : s.scene.materials)
    emitted_xyz.push_back(m.emission && with_emission ? spectrum_xyz(*m.emission)
                                                      : Eigen::Vector3d::Zero());
  const Eigen::MatrixXd xyz = weight * s.reflected.cast<double>().transpose();
  Eigen::MatrixXd out(s.scene.mesh.face_count(), 3);
  for (int f = 0; f < s.scene.mesh.face_count(); ++f)
    out.row(f) = (xyz.col(f) + emitted_xyz[s.scene.mesh.material(f)]).transpose();
  return out;
}

/// The exposure (per cd m^-2) that puts the area-weighted log-average of the patches' luminance
/// at 0.18: auto_exposure's rule (Reinhard et al. 2002) with patches for pixels; black patches
/// are left out, and an all-black solution gives 1.
double display_exposure(const Solution& s, const Eigen::MatrixXd& xyz) {
  double log_sum = 0.0, area = 0.0;
  for (int f = 0; f < s.scene.mesh.face_count(); ++f) {
    const double y = xyz(f, 1), a = s.scene.mesh.area(f);
    if (!(y > 0.0 && std::isfinite(y) && a > 0.0)) continue;
    log_sum += a * std::log(y);
    area += a;
  }
  return area > 0.0 ? 0.18 / std::exp(log_sum / area) : 1.0;
}

/// display_srgb: 8-bit sRGB of each patch's XYZ at exposure through the clamp curve.
vtkSmartPointer<vtkUnsignedCharArray> display_colours(const Eigen::MatrixXd& xyz, double exposure) {
  ToneSettings tone;
  tone.exposure = exposure;
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName("display_srgb");
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(xyz.rows());
  for (Eigen::Index f = 0; f < xyz.rows(); ++f)
    a->SetTypedTuple(f, display_srgb(xyz.row(f).transpose(), tone).data());
  for (int c = 0; c < 3; ++c) a->SetComponentName(c, std::string(1, "RGB"[c]).c_str());
  return a;
}

void add_cell_data(vtkPolyData* poly, const Solution& s, const std::vector<std::string>& bins) {
  const PatchMesh& mesh = s.scene.mesh;
  const int faces = mesh.face_count();
  vtkCellData* cd = poly->GetCellData();
  const Eigen::MatrixXf total = s.emitted + s.reflected;
  cd->AddArray(float_array("radiosity", total, bins));
  cd->AddArray(float_array("reflected", s.reflected, bins));
  cd->AddArray(float_array("emission", s.emitted, bins));

  Eigen::MatrixXf rho(faces, s.scene.grid.bins());
  for (int b = 0; b < s.scene.grid.bins(); ++b) {
    std::vector<float> per_material;
    for (const Material& m : s.scene.materials)
      per_material.push_back(static_cast<float>(
          m.reflectance.average(s.scene.grid.lower_nm(b), s.scene.grid.upper_nm(b))));
    for (int f = 0; f < faces; ++f) rho(f, b) = per_material[mesh.material(f)];
  }
  cd->AddArray(float_array("reflectance", rho, bins));

  const Eigen::MatrixXd xyz = patch_xyz(s, true);
  cd->AddArray(float_array("luminance", xyz.col(1).cast<float>(), {}));
  cd->AddArray(float_array("reflected_luminance", patch_xyz(s, false).col(1).cast<float>(), {}));
  Eigen::MatrixXf rgb(faces, 3);
  for (int f = 0; f < faces; ++f)
    rgb.row(f) = xyz_to_linear_srgb(xyz.row(f).transpose()).cast<float>().transpose();
  cd->AddArray(float_array("srgb", rgb, {"R", "G", "B"}));
  cd->AddArray(display_colours(xyz, display_exposure(s, xyz)));
  // What ParaView colours by when the file is opened: the lamps' emission would take the whole
  // colour map (10,000 cd m^-2 against walls of 1-100), their reflection does not.
  cd->SetActiveScalars("reflected_luminance");

  auto material = vtkSmartPointer<vtkIntArray>::New();
  auto surface = vtkSmartPointer<vtkIntArray>::New();
  auto patch = vtkSmartPointer<vtkIntArray>::New();
  patch->SetName("patch");
  auto area = vtkSmartPointer<vtkDoubleArray>::New();
  auto normal = vtkSmartPointer<vtkDoubleArray>::New();
  material->SetName("material");
  surface->SetName("surface");
  area->SetName("area");
  normal->SetName("normal");
  normal->SetNumberOfComponents(3);
  for (int f = 0; f < faces; ++f) {
    material->InsertNextValue(mesh.material(f));
    surface->InsertNextValue(mesh.surface(f));
    patch->InsertNextValue(mesh.patch(f));
    area->InsertNextValue(mesh.area(f));
    normal->InsertNextTuple(mesh.normal(f).data());
  }
  for (vtkDataArray* a : {static_cast<vtkDataArray*>(material), static_cast<vtkDataArray*>(surface),
                          static_cast<vtkDataArray*>(patch), static_cast<vtkDataArray*>(area),
                          static_cast<vtkDataArray*>(normal)})
    cd->AddArray(a);
}

std::vector<std::string> extension_policies(const std::vector<Material>& materials) {
  std::vector<std::string> lines;
  auto line = [&](const std::string& what, const Spectrum& s) {
    lines.push_back(what + ": " + s.describe() +
                    (s.analytic() ? "; defined at every wavelength, no extension"
                                  : std::string("; outside its data: ") + to_string(s.extension())));
  };
  for (const Material& m : materials) {
    line(m.name + ".reflectance", m.reflectance);
    if (m.emission) line(m.name + ".emission", *m.emission);
  }
  return lines;
}

std::uint64_t checksum(const Solution& s) {
  const PatchMesh& mesh = s.scene.mesh;
  std::vector<double> xyz;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p = mesh.point(v);
    xyz.insert(xyz.end(), p.data(), p.data() + 3);
  }
  std::vector<int> ids;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const std::array<int, 3> t = mesh.triangle(f);
    ids.insert(ids.end(), {t[0], t[1], t[2], mesh.material(f), mesh.surface(f)});
  }
  return detail::content_checksum(xyz, ids, {&s.reflected, &s.emitted, &s.vertex_reflected});
}

void add_scene_fields(vtkFieldData* fd, const Solution& s) {
  add_number(fd, "relrad_format_version", solution_format_version);
  add_texts(fd, "relrad_version", {RELRAD_VERSION});
  add_texts(fd, "content_checksum", {hex(checksum(s))});
  add_numbers(fd, "bin_edges_nm", s.scene.grid.edges_nm());
  add_number(fd, "max_beta", s.scene.max_beta);
  add_number(fd, "display_exposure", display_exposure(s, patch_xyz(s, true)));
  std::vector<std::string> names, reflectance, emission;
  for (const Material& m : s.scene.materials) {
    names.push_back(m.name);
    reflectance.push_back(detail::spectrum_to_json(m.reflectance).dump());
    emission.push_back(m.emission ? detail::spectrum_to_json(*m.emission).dump() : "null");
  }
  add_texts(fd, "materials", names);
  add_texts(fd, "material_reflectance", reflectance);
  add_texts(fd, "material_emission", emission);
  add_texts(fd, "extension_policies", extension_policies(s.scene.materials));
  add_texts(fd, "surface_names", s.scene.mesh.surface_names());
  add_texts(fd, "scene_file", {s.scene.source_file});
  add_texts(fd, "scene_hash", {s.scene.source_hash});
  add_texts(fd, "scene_warnings", s.scene.warnings);
  add_texts(fd, "meshing_report", {detail::meshing_to_json(s.scene.meshing).dump()});
  std::vector<std::string> units;
  for (const SolutionArrayUnit& u : solution_array_units())
    units.push_back(std::string(u.name) + " (" + u.location + "): " + u.unit);
  add_texts(fd, "units", units);
}

void add_report_fields(vtkFieldData* fd, const SolverReport& r) {
  add_texts(fd, "solver_method", {r.method});
  add_texts(fd, "solver_stop_reason", {r.stop_reason});
  add_number(fd, "solver_iterations", r.iterations);
  add_number(fd, "solver_max_iterations", r.max_iterations);
  add_number(fd, "solver_residual", r.residual);
  add_number(fd, "solver_tolerance", r.tolerance);
  add_number(fd, "solver_links", static_cast<double>(r.links));
  add_number(fd, "solver_rays", static_cast<double>(r.rays));
  add_number(fd, "solver_threads", r.threads);
  // A 64-bit seed does not fit a double exactly.
  auto seed = vtkSmartPointer<vtkTypeUInt64Array>::New();
  seed->SetName("solver_seed");
  seed->InsertNextValue(r.seed);
  fd->AddArray(seed);
  add_number(fd, "time_form_factors_s", r.form_factor_seconds);
  add_number(fd, "time_visibility_s", r.visibility_seconds);
  add_number(fd, "time_solve_s", r.solve_seconds);
  add_number(fd, "time_total_s", r.total_seconds);
  add_number(fd, "peak_memory_mb", r.peak_memory_mb);
  add_number(fd, "solver_emitted_w", r.emitted_w);
  add_number(fd, "solver_absorbed_w", r.absorbed_w);
  add_number(fd, "solver_absorbed_back_w", r.absorbed_back_w);
  add_number(fd, "solver_escaped_w", r.escaped_w);
}

void check_shapes(const Solution& s) {
  const PatchMesh& mesh = s.scene.mesh;
  const Eigen::Index bins = s.scene.grid.bins();
  auto check = [&](const Eigen::MatrixXf& m, Eigen::Index rows, const char* what) {
    if (m.rows() != rows || m.cols() != bins)
      throw std::invalid_argument(std::string("write_solution: ") + what + " is " +
                                  std::to_string(m.rows()) + " x " + std::to_string(m.cols()) +
                                  ", expected " + std::to_string(rows) + " x " +
                                  std::to_string(bins));
  };
  check(s.reflected, mesh.face_count(), "reflected");
  check(s.emitted, mesh.face_count(), "emitted");
  check(s.vertex_reflected, mesh.vertex_count(), "vertex_reflected");
  for (int f = 0; f < mesh.face_count(); ++f)
    if (mesh.material(f) < 0 || mesh.material(f) >= static_cast<int>(s.scene.materials.size()))
      throw std::invalid_argument("write_solution: face " + std::to_string(f) +
                                  " has no material " + std::to_string(mesh.material(f)));
}

}  // namespace

void write_solution(const std::filesystem::path& file, const Solution& solution) {
  check_shapes(solution);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  add_geometry(poly, solution.scene.mesh);
  const std::vector<std::string> bins = bin_names(solution.scene.grid);
  add_cell_data(poly, solution, bins);
  poly->GetPointData()->AddArray(float_array("reflected", solution.vertex_reflected, bins));
  auto fd = vtkSmartPointer<vtkFieldData>::New();
  add_scene_fields(fd, solution);
  add_report_fields(fd, solution.report);
  poly->SetFieldData(fd);

  write_polydata(file, poly);
}

}  // namespace relrad
