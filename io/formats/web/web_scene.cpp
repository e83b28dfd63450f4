#include "io/formats/web/web_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "radiosity/cie.hpp"
#include "view/emission_xyz_table.hpp"

namespace relrad {

namespace {

constexpr char magic[9] = "RELRADW1";

/// Arrays appended after the header, each 4-byte aligned.
class ArrayBlob {
 public:
  template <class T>
  void add(const std::string& name, const std::vector<T>& values, int columns) {
    static_assert(sizeof(T) == 4);
    const size_t offset = m_bytes.size();
    m_bytes.resize(offset + values.size() * 4);
    if (!values.empty()) std::memcpy(m_bytes.data() + offset, values.data(), values.size() * 4);
    m_index[name] = {{"offset", offset},
                     {"type", std::is_same_v<T, float> ? "float32" : "uint32"},
                     {"count", values.size()},
                     {"columns", columns}};
  }
  const nlohmann::json& index() const { return m_index; }
  const std::vector<std::uint8_t>& bytes() const { return m_bytes; }

 private:
  nlohmann::json m_index = nlohmann::json::object();
  std::vector<std::uint8_t> m_bytes;
};

double relative_error(const Eigen::Vector3d& value, const Eigen::Vector3d& exact, double floor) {
  const double scale = std::max(exact.cwiseAbs().maxCoeff(), floor);
  return scale > 0.0 ? (value - exact).cwiseAbs().maxCoeff() / scale : 0.0;
}

/// Planar pieces of the surfaces: faces of one surface with the same normal (to 1e-6).
std::vector<std::uint32_t> face_regions(const PatchMesh& mesh) {
  std::map<std::tuple<int, long, long, long>, std::uint32_t> ids;
  std::vector<std::uint32_t> region(mesh.face_count());
  for (int f = 0; f < mesh.face_count(); ++f) {
    const Eigen::Vector3d& n = mesh.normal(f);
    const auto key = std::make_tuple(mesh.surface(f), std::lround(n.x() * 1e6),
                                     std::lround(n.y() * 1e6), std::lround(n.z() * 1e6));
    region[f] = ids.emplace(key, static_cast<std::uint32_t>(ids.size())).first->second;
  }
  return region;
}

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

EmissionTable build_emission_table(const Spectrum& emission, double d_min, double d_max,
                                   double tolerance) {
  const double lo = std::log(d_min), hi = std::log(d_max);
  EmissionTable t;
  for (double step = 1.0 / 256.0;; step *= 0.5) {
    const int intervals = std::max(1, static_cast<int>(std::ceil((hi - lo) / step)));
    t.log_d_min = lo;
    t.log_step = std::max(hi - lo, 1e-12) / intervals;
    std::vector<Eigen::Vector3d> nodes(intervals + 1);
    double peak = 0.0;
    for (int i = 0; i <= intervals; ++i) {
      nodes[i] = shifted_cmf_integral(emission, std::exp(lo + i * t.log_step));
      peak = std::max(peak, nodes[i].cwiseAbs().maxCoeff());
    }
    t.max_error = 0.0;
    for (int i = 0; i < intervals; ++i) {
      const Eigen::Vector3d exact = shifted_cmf_integral(emission, std::exp(lo + (i + 0.5) * t.log_step));
      t.max_error = std::max(t.max_error, relative_error(0.5 * (nodes[i] + nodes[i + 1]), exact, 1e-9 * peak));
    }
    if (t.max_error <= tolerance || step <= 1.0 / 16384.0) {
      t.values.clear();
      for (const Eigen::Vector3d& g : nodes)
        for (int c = 0; c < 3; ++c) t.values.push_back(static_cast<float>(g[c]));
      return t;
    }
  }
}

std::vector<std::uint8_t> web_scene_container(const Solution& solution,
                                              const WebSceneOptions& options) {
  const PatchMesh& mesh = solution.scene.mesh;
  const WavelengthGrid& grid = solution.scene.grid;
  const int bins = grid.bins(), vertices = mesh.vertex_count(), faces = mesh.face_count();
  ArrayBlob blob;
  std::vector<float> positions;
  for (int v = 0; v < vertices; ++v)
    for (int c = 0; c < 3; ++c) positions.push_back(static_cast<float>(mesh.point(v)[c]));
  blob.add("positions", positions, 3);
  std::vector<std::uint32_t> triangles, material;
  for (int f = 0; f < faces; ++f) {
    for (int k : mesh.triangle(f)) triangles.push_back(static_cast<std::uint32_t>(k));
    material.push_back(static_cast<std::uint32_t>(mesh.material(f)));
  }
  blob.add("triangles", triangles, 3);
  blob.add("face_material", material, 1);
  blob.add("face_region", face_regions(mesh), 1);
  // Radiance, as SceneView holds it: the vertex reconstruction of reflected radiosity / pi.
  std::vector<float> radiance(static_cast<size_t>(vertices) * bins);
  for (int v = 0; v < vertices; ++v)
    for (int i = 0; i < bins; ++i)
      radiance[static_cast<size_t>(v) * bins + i] =
          static_cast<float>(solution.vertex_reflected(v, i) / std::numbers::pi);
  blob.add("vertex_radiance", radiance, bins);
  std::vector<float> cumulative, bar, remaining;
  const int nodes = static_cast<int>(std::lround(cie_max_nm - cie_min_nm)) + 1;
  for (int i = 0; i < nodes; ++i) {
    const Eigen::Vector3d c = cie_cumulative(cie_min_nm + i), b = cie_xyz_bar(cie_min_nm + i);
    for (int k = 0; k < 3; ++k) {
      cumulative.push_back(static_cast<float>(c[k]));
      bar.push_back(static_cast<float>(b[k]));
      remaining.push_back(static_cast<float>(cie_cumulative(cie_max_nm)[k] - c[k]));
    }
  }
  blob.add("cie_cumulative", cumulative, 3);
  blob.add("cie_bar", bar, 3);
  blob.add("cie_remaining", remaining, 3);

  // D over every direction of every observer the grid serves, with a margin for rounding.
  const double beta = grid.max_beta_supported();
  const double d_min = doppler_min(beta) * (1.0 - 1e-6), d_max = 1.0 / doppler_min(beta) * (1.0 + 1e-6);
  std::vector<float> emission;
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : solution.scene.materials) {
    nlohmann::json j = {{"name", m.name}, {"emits", m.emission.has_value()}};
    if (m.emission) {
      const EmissionTable t = build_emission_table(*m.emission, d_min, d_max, options.emission_tolerance);
      j["table_offset"] = emission.size() / 3;
      j["table_nodes"] = t.values.size() / 3;
      j["log_d_min"] = t.log_d_min;
      j["log_step"] = t.log_step;
      j["table_max_error"] = t.max_error;
      j["unshifted"] = vec_json(shifted_cmf_integral(*m.emission, 1.0));
      emission.insert(emission.end(), t.values.begin(), t.values.end());
    }
    materials.push_back(j);
  }
  blob.add("emission", emission, 3);

  const CameraSpec& pose = options.pose;
  nlohmann::json header = {
      {"format", "relrad web scene"},
      {"format_version", web_scene_format_version},
      {"relrad_version", RELRAD_VERSION},
      {"solution", options.solution_name},
      {"vertices", vertices},
      {"faces", faces},
      {"bins", bins},
      {"bin_edges_nm", grid.edges_nm()},
      {"max_beta", solution.scene.max_beta},
      {"max_beta_supported", beta},
      {"doppler_range", {d_min, d_max}},
      {"cie_first_nm", cie_min_nm},
      {"luminous_efficacy_lm_per_w", luminous_efficacy},
      {"materials", materials},
      {"pose", {{"position_m", vec_json(pose.position_m)}, {"beta", vec_json(pose.beta)},
                {"forward", vec_json(pose.forward)}, {"up", vec_json(pose.up)},
                {"fov_deg", pose.vertical_fov_deg}}},
      {"units", {{"positions", "m, scene frame"},
                 {"vertex_radiance", "W m^-2 sr^-1 nm^-1 (reflected radiosity / pi, bin averages)"},
                 {"cie", "CIE 1931 2-degree CMFs at 1 nm and their integral from 360 nm, nm"},
                 {"emission", "G(D) = integral of E(l'/D) CMF(l') dl', W m^-2 sr^-1"}}},
      {"arrays", blob.index()}};
  std::string text = header.dump();
  while (text.size() % 4) text.push_back(' ');
  std::vector<std::uint8_t> out(magic, magic + 8);
  const std::uint32_t length = static_cast<std::uint32_t>(text.size());
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(length >> (8 * k)));
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), blob.bytes().begin(), blob.bytes().end());
  return out;
}

nlohmann::json web_scene_header(const std::vector<std::uint8_t>& container) {
  if (container.size() < 12 || std::memcmp(container.data(), magic, 8) != 0)
    throw std::invalid_argument("not a relrad web scene");
  std::uint32_t length = 0;
  for (int k = 0; k < 4; ++k) length |= static_cast<std::uint32_t>(container[8 + k]) << (8 * k);
  if (container.size() < 12 + static_cast<size_t>(length))
    throw std::invalid_argument("truncated relrad web scene");
  return nlohmann::json::parse(container.begin() + 12, container.begin() + 12 + length);
}

}  // namespace relrad
