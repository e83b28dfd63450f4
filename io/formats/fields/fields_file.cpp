#include "io/formats/fields/fields_file.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "io/guards/atomic_file.hpp"
#include "io/formats/vtk/vtk_writer.hpp"
#include "mesh/patch_mesh.hpp"

namespace relrad {

namespace {

template <class Array>
vtkSmartPointer<Array> named(const char* name, int components, size_t tuples) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
  return a;
}

vtkSmartPointer<vtkDoubleArray> scalars(const char* name, const std::vector<double>& v) {
  auto a = named<vtkDoubleArray>(name, 1, v.size());
  for (size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
  return a;
}

using ComponentNames = std::array<const char*, 3>;
constexpr ComponentNames rgb_names{"R", "G", "B"}, xyz_names{"X", "Y", "Z"};

void name_components(vtkDataArray* a, const ComponentNames& names) {
  for (int c = 0; c < 3; ++c) a->SetComponentName(c, names[c]);
}

vtkSmartPointer<vtkDoubleArray> vectors(const char* name, const std::vector<Eigen::Vector3d>& v,
                                        const ComponentNames& names = xyz_names) {
  auto a = named<vtkDoubleArray>(name, 3, v.size());
  for (size_t i = 0; i < v.size(); ++i) a->SetTypedTuple(static_cast<vtkIdType>(i), v[i].data());
  name_components(a, names);
  return a;
}

/// The display colour of each absolute XYZ (Y in cd m^-2) through tone, as the PNG of the same
/// view shows it: ParaView draws it as it is with Map Scalars off.
vtkSmartPointer<vtkUnsignedCharArray> display_colours(const std::vector<Eigen::Vector3d>& xyz,
                                                      const ToneSettings& tone) {
  auto a = named<vtkUnsignedCharArray>("display_srgb", 3, xyz.size());
  for (size_t i = 0; i < xyz.size(); ++i)
    a->SetTypedTuple(static_cast<vtkIdType>(i), display_srgb(xyz[i], tone).data());
  name_components(a, rgb_names);
  return a;
}

void add_string(vtkFieldData* fd, const std::string& name, const std::string& value) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName(name.c_str());
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void add_doubles(vtkFieldData* fd, const char* name, std::initializer_list<double> values) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  for (double x : values) a->InsertNextValue(x);
  fd->AddArray(a);
}

/// The observer, camera basis and units shared by both kinds of file.
vtkSmartPointer<vtkFieldData> observer_field_data(const Camera& camera, const FileTime& time,
                                                  const ToneSettings& tone,
                                                  const FieldMetadata& extra,
                                                  const std::string& units) {
  auto fd = vtkSmartPointer<vtkFieldData>::New();
  // VTK's XML readers take a field array named TimeValue as the dataset's time, so a series of
  // these files keeps its time axis in ParaView without the .pvd.
  if (time.proper_time_s) add_doubles(fd, "TimeValue", {*time.proper_time_s});
  const CameraSpec& s = camera.spec();
  add_doubles(fd, "observer_position_m", {s.position_m.x(), s.position_m.y(), s.position_m.z()});
  add_doubles(fd, "observer_time_s", {s.time_s});
  add_doubles(fd, "observer_beta", {s.beta.x(), s.beta.y(), s.beta.z()});
  add_doubles(fd, "observer_gamma", {camera.aberration().gamma()});
  for (auto [name, v] :
       {std::pair{"camera_forward", camera.forward()}, std::pair{"camera_right", camera.right()},
        std::pair{"camera_up", camera.up()}})
    add_doubles(fd, name, {v.x(), v.y(), v.z()});
  add_doubles(fd, "camera_vertical_fov_deg", {s.vertical_fov_deg});
  add_doubles(fd, "tone_exposure", {tone.exposure});
  add_string(fd, "tone_curve", to_string(tone.curve));
  add_string(fd, "units", units);
  for (const auto& [name, value] : extra) add_string(fd, name, value);
  return fd;
}

vtkSmartPointer<vtkCellArray> triangles(const std::vector<std::array<int, 3>>& tris) {
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(static_cast<vtkIdType>(tris.size()),
                       static_cast<vtkIdType>(3 * tris.size()));
  for (const auto& t : tris) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  return cells;
}

const char* fields_units =
    "display_srgb: 8-bit sRGB display colour (R, G, B) through tone_exposure (per cd m^-2) and "
    "tone_curve, as the PNG of this view; doppler: 1 (D = lambda'/lambda); luminance, "
    "rest_luminance: cd m^-2; xyz: CIE 1931 (X, Y, Z), Y in cd m^-2; linear_srgb: linear sRGB "
    "(R, G, B; D65), absolute (luminance in cd m^-2), brought into gamut; gain: 1 (luminance / "
    "rest_luminance, NaN for black patches); visible: 0/1; distance (scene frame), "
    "apparent_distance (observer frame): m; direction_observer: unit (X, Y, Z), observer frame "
    "(boost axes); material, surface: indices into the solution's materials and surface_names; "
    "Points: m, scene frame; observer_position_m: m; observer_time_s: s (scene time); "
    "observer_beta: c; TimeValue (fly-throughs): s, the observer's proper time";

}  // namespace

void write_fields(const std::filesystem::path& file, const PatchMesh& mesh, const ObserverFields& f,
                  const Camera& camera, const ToneSettings& tone, const FileTime& time,
                  const FieldMetadata& metadata) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) points->SetPoint(v, mesh.point(v).data());
  poly->SetPoints(points);
  std::vector<std::array<int, 3>> tris(mesh.face_count());
  for (int i = 0; i < mesh.face_count(); ++i) tris[i] = mesh.triangle(i);
  poly->SetPolys(triangles(tris));

  const size_t n = f.doppler.size();
  std::vector<double> luminance(n);
  for (size_t i = 0; i < n; ++i) luminance[i] = f.xyz[i].y();
  auto visible = named<vtkUnsignedCharArray>("visible", 1, n);
  auto material = named<vtkIntArray>("material", 1, n);
  auto surface = named<vtkIntArray>("surface", 1, n);
  for (size_t i = 0; i < n; ++i) {
    visible->SetValue(static_cast<vtkIdType>(i), f.visible[i]);
    material->SetValue(static_cast<vtkIdType>(i), mesh.material(static_cast<int>(i)));
    surface->SetValue(static_cast<vtkIdType>(i), mesh.surface(static_cast<int>(i)));
  }
  vtkCellData* cd = poly->GetCellData();
  cd->AddArray(display_colours(f.xyz, tone));
  cd->AddArray(scalars("doppler", f.doppler));
  cd->AddArray(scalars("luminance", luminance));
  cd->AddArray(vectors("xyz", f.xyz));
  cd->AddArray(vectors("linear_srgb", f.linear_srgb, rgb_names));
  cd->AddArray(scalars("rest_luminance", f.rest_luminance));
  cd->AddArray(scalars("gain", f.gain));
  cd->AddArray(visible);
  cd->AddArray(scalars("distance", f.distance_m));
  cd->AddArray(scalars("apparent_distance", f.apparent_distance_m));
  cd->AddArray(vectors("direction_observer", f.direction_observer));
  cd->AddArray(material);
  cd->AddArray(surface);
  cd->SetActiveScalars("doppler");
  poly->SetFieldData(observer_field_data(camera, time, tone, metadata, fields_units));
  write_polydata(file, poly);
}

/// Per triangle, the mean of a per-vertex quantity over its three corners.
template <class T>
std::vector<T> triangle_means(const ApparentMesh& m, const std::vector<T>& per_vertex) {
  std::vector<T> out(m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& [a, b, c] = m.triangles[t];
    out[t] = (per_vertex[a] + per_vertex[b] + per_vertex[c]) / 3.0;
  }
  return out;
}

void write_apparent_mesh(const std::filesystem::path& file, const ApparentMesh& m,
                         const Camera& camera, const ToneSettings& tone, const FileTime& time,
                         const FieldMetadata& metadata) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(m.positions.size()));
  for (size_t v = 0; v < m.positions.size(); ++v)
    points->SetPoint(static_cast<vtkIdType>(v), m.positions[v].data());
  poly->SetPoints(points);
  poly->SetPolys(triangles(m.triangles));
  // Scene-frame place of every vertex: a map of the points, so point data.
  poly->GetPointData()->AddArray(vectors("scene_position", m.scene_position_m));

  // Colours are cell data, as in the fields file: each triangle the mean of its corners.
  const std::vector<Eigen::Vector3d> xyz = triangle_means(m, m.xyz);
  const std::vector<Eigen::Vector3d> rgb = triangle_means(m, m.linear_srgb);
  const std::vector<double> doppler = triangle_means(m, m.doppler);
  std::vector<double> luminance(xyz.size());
  for (size_t t = 0; t < xyz.size(); ++t) luminance[t] = xyz[t].y();
  auto patch = named<vtkIntArray>("patch", 1, m.triangles.size());
  auto level = named<vtkIntArray>("level", 1, m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    patch->SetValue(static_cast<vtkIdType>(t), m.triangle_patch[t]);
    level->SetValue(static_cast<vtkIdType>(t), m.triangle_level[t]);
  }
  vtkCellData* cd = poly->GetCellData();
  cd->AddArray(display_colours(xyz, tone));
  cd->AddArray(vectors("linear_srgb", rgb, rgb_names));
  cd->AddArray(vectors("xyz", xyz));
  cd->AddArray(scalars("luminance", luminance));
  cd->AddArray(scalars("doppler", doppler));
  cd->AddArray(patch);
  cd->AddArray(level);
  cd->SetActiveScalars("display_srgb");

  auto fd = observer_field_data(
      camera, time, tone, metadata,
      "Points: m, observer frame, relative to the observer; cells: display_srgb: 8-bit sRGB "
      "display colour (R, G, B) through tone_exposure (per cd m^-2) and tone_curve, as the PNG "
      "of this view; linear_srgb: linear sRGB (R, G, B; D65), absolute (luminance in cd m^-2), "
      "brought into gamut; xyz: CIE 1931 (X, Y, Z), Y in cd m^-2; luminance: cd m^-2; doppler: "
      "1 (each the mean of the triangle's corners); patch: the solution's cell; level: "
      "subdivision level; points: scene_position: m, scene frame; TimeValue (fly-throughs): s, "
      "the observer's proper time");
  add_string(fd, "axes",
             m.camera_axes ? "camera: x = right, y = up, z = -forward; a camera at the origin "
                             "looking down -z with view-up +y and view angle "
                             "camera_vertical_fov_deg shows the picture"
                           : "boost: axes of the pure boost from the scene frame");
  poly->SetFieldData(fd);
  write_polydata(file, poly);
}

void write_pvd(const std::filesystem::path& file, const std::vector<CollectionEntry>& entries) {
  write_file_atomically(file, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    char time[40];
    for (const auto& e : entries) {
      std::snprintf(time, sizeof time, "%.17g", e.timestep);
      out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"0\" file=\"" << e.file
          << "\"/>\n";
    }
    out << "  </Collection>\n</VTKFile>\n";
    out.flush();
    if (!out) throw OutputError("cannot write '" + file.string() + "'");
  });
}

void write_observer_files(const SceneView& view, const Camera& camera,
                          const ShadingOptions& shading, const ToneSettings& tone,
                          const std::filesystem::path& fields_file,
                          const std::filesystem::path& apparent_file, const FieldMetadata& metadata,
                          const ApparentMeshOptions& options, const FileTime& time) {
  if (fields_file.empty() && apparent_file.empty()) return;
  ShadingOptions colour_only = shading;
  colour_only.spectral_nm.clear();  // the files hold colour, not spectra
  const Shader shader(view, camera.aberration().speed(), colour_only);
  const CameraSpec& s = camera.spec();
  if (!fields_file.empty()) {
    const ObserverState observer{s.position_m, s.time_s, s.beta};
    write_fields(fields_file, view.mesh(), compute_observer_fields(view, shader, observer), camera,
                 tone, time, metadata);
  }
  if (!apparent_file.empty())
    write_apparent_mesh(apparent_file,
                        build_apparent_mesh(view, shader, camera.frame(), &camera, options), camera,
                        tone, time, metadata);
}

}  // namespace relrad
