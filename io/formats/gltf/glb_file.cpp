#include "io/formats/gltf/glb_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "io/guards/atomic_file.hpp"
#include "radiosity/cie.hpp"
#include "view/tonemap.hpp"

namespace relrad {

namespace {

constexpr std::uint32_t gl_float = 5126, gl_unsigned_int = 5125;
constexpr std::uint32_t gl_array_buffer = 34962, gl_element_array_buffer = 34963;

/// The BIN chunk and the buffer views / accessors describing it.
struct BinBuilder {
  std::vector<std::uint8_t> bytes;
  nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array();

  template <class T>
  int add(const std::vector<T>& values, const char* type, int components, std::uint32_t target,
          bool bounds) {
    const size_t offset = bytes.size();
    bytes.resize(offset + values.size() * sizeof(T));
    std::memcpy(bytes.data() + offset, values.data(), values.size() * sizeof(T));
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)},
                     {"target", target}});
    nlohmann::json a = {{"bufferView", views.size() - 1},
                        {"componentType", std::is_same_v<T, float> ? gl_float : gl_unsigned_int},
                        {"count", values.size() / components},
                        {"type", type}};
    if (bounds) {  // POSITION needs min and max
      std::vector<float> lo(components, INFINITY), hi(components, -INFINITY);
      for (size_t i = 0; i < values.size(); ++i) {
        lo[i % components] = std::min<float>(lo[i % components], values[i]);
        hi[i % components] = std::max<float>(hi[i % components], values[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  }
};

/// Rest-frame XYZ (Y in cd m^-2) per vertex: reflected radiance plus its surface's emission.
std::vector<Eigen::Vector3d> vertex_xyz(const Solution& s) {
  const PatchMesh& mesh = s.scene.mesh;
  const WavelengthGrid& grid = s.scene.grid;
  std::vector<Eigen::Vector3d> xyz(mesh.vertex_count(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> weights(grid.bins());
  for (int i = 0; i < grid.bins(); ++i)
    weights[i] = luminous_efficacy * (cie_cumulative(grid.upper_nm(i)) - cie_cumulative(grid.lower_nm(i)));
  for (int v = 0; v < mesh.vertex_count(); ++v)
    for (int i = 0; i < grid.bins(); ++i) xyz[v] += weights[i] * (s.vertex_reflected(v, i) / std::numbers::pi);
  std::vector<char> emitted(mesh.vertex_count(), 0);
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto& m = s.scene.materials[mesh.material(f)];
    if (!m.emission) continue;
    const Eigen::Vector3d e = spectrum_xyz(*m.emission);
    for (int v : mesh.triangle(f))
      if (!emitted[v]) {
        emitted[v] = 1;
        xyz[v] += e;
      }
  }
  return xyz;
}

double auto_face_exposure(const Solution& s, const std::vector<Eigen::Vector3d>& xyz) {
  const PatchMesh& mesh = s.scene.mesh;
  double log_sum = 0.0, area = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    const double y = (xyz[a].y() + xyz[b].y() + xyz[c].y()) / 3.0;
    if (!(y > 0.0)) continue;
    log_sum += mesh.area(f) * std::log(y);
    area += mesh.area(f);
  }
  return area > 0.0 ? 0.18 / std::exp(log_sum / area) : 1.0;
}

}  // namespace

std::vector<std::uint8_t> glb_bytes(const Solution& s, const GlbOptions& options) {
  const PatchMesh& mesh = s.scene.mesh;
  const int n = mesh.vertex_count(), bins = s.scene.grid.bins();
  std::vector<float> position, normal(3 * static_cast<size_t>(n), 0.0f), colour;
  std::vector<std::uint32_t> index;
  for (int v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c) position.push_back(static_cast<float>(mesh.point(v)[c]));
  for (int f = 0; f < mesh.face_count(); ++f)
    for (int v : mesh.triangle(f)) {
      index.push_back(static_cast<std::uint32_t>(v));
      for (int c = 0; c < 3; ++c) normal[3 * v + c] += static_cast<float>(mesh.area(f) * mesh.normal(f)[c]);
    }
  for (int v = 0; v < n; ++v) {
    Eigen::Map<Eigen::Vector3f> nv(&normal[3 * v]);
    if (nv.norm() > 0.0f) nv.normalize();
  }
  const std::vector<Eigen::Vector3d> xyz = vertex_xyz(s);
  const double exposure = options.exposure > 0.0 ? options.exposure : auto_face_exposure(s, xyz);
  for (const Eigen::Vector3d& x : xyz) {
    const Eigen::Vector3d rgb = bring_into_gamut(xyz_to_linear_srgb(x)) * exposure;
    for (int c = 0; c < 3; ++c) colour.push_back(static_cast<float>(std::clamp(rgb[c], 0.0, 1.0)));
  }
  BinBuilder bin;
  nlohmann::json attributes = {
      {"POSITION", bin.add(position, "VEC3", 3, gl_array_buffer, true)},
      {"NORMAL", bin.add(normal, "VEC3", 3, gl_array_buffer, false)},
      {"COLOR_0", bin.add(colour, "VEC3", 3, gl_array_buffer, false)}};
  for (int k = 0; 4 * k < bins; ++k) {
    std::vector<float> lanes(4 * static_cast<size_t>(n), 0.0f);
    for (int v = 0; v < n; ++v)
      for (int j = 0; j < 4 && 4 * k + j < bins; ++j) lanes[4 * v + j] = s.vertex_reflected(v, 4 * k + j);
    attributes["_RADIOSITY_" + std::to_string(k)] = bin.add(lanes, "VEC4", 4, gl_array_buffer, false);
  }
  const int indices = bin.add(index, "SCALAR", 1, gl_element_array_buffer, false);
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : s.scene.materials)
    materials.push_back({{"name", m.name}, {"emits", m.emission.has_value()}});
  nlohmann::json gltf = {
      {"asset",
       {{"version", "2.0"},
        {"generator", "relrad " RELRAD_VERSION},
        {"extras",
         {{"relrad",
           {{"solution", options.solution_name},
            {"bin_edges_nm", s.scene.grid.edges_nm()},
            {"radiosity_attributes", "_RADIOSITY_k holds bins 4k..4k+3 (VEC4, last padded with 0)"},
            {"radiosity_unit", "W m^-2 nm^-1 (reflected radiosity, bin averages, scene frame)"},
            {"color_0", "linear sRGB of the rest-frame colour (reflected + emitted) x exposure, clamped"},
            {"exposure_per_cd_m2", exposure},
            {"length_unit", "m"},
            {"max_beta", s.scene.max_beta},
            {"materials", materials}}}}}}},
      {"extensionsUsed", {"KHR_materials_unlit"}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"name", "relrad solution"}}}},
      {"materials", {{{"name", "precomputed lighting (COLOR_0)"},
                      {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}},
                                                {"metallicFactor", 0}, {"roughnessFactor", 1}}},
                      {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}}}},
      {"meshes", {{{"primitives", {{{"attributes", attributes}, {"indices", indices},
                                    {"material", 0}, {"mode", 4}}}}}}},
      {"buffers", {{{"byteLength", bin.bytes.size()}}}},
      {"bufferViews", bin.views},
      {"accessors", bin.accessors}};
  std::string json = gltf.dump();
  while (json.size() % 4) json.push_back(' ');
  while (bin.bytes.size() % 4) bin.bytes.push_back(0);
  std::vector<std::uint8_t> out;
  auto u32 = [&](std::uint32_t x) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(x >> (8 * k)));
  };
  u32(0x46546C67);  // "glTF"
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.bytes.size()));
  u32(static_cast<std::uint32_t>(json.size()));
  u32(0x4E4F534A);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  u32(static_cast<std::uint32_t>(bin.bytes.size()));
  u32(0x004E4942);  // "BIN\0"
  out.insert(out.end(), bin.bytes.begin(), bin.bytes.end());
  return out;
}

void write_glb(const std::filesystem::path& file, const Solution& solution, const GlbOptions& options) {
  const std::vector<std::uint8_t> bytes = glb_bytes(solution, options);
  write_file_atomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw OutputError(file.string() + ": cannot write");
  });
}

}  // namespace relrad
