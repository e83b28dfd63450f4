// Internals of the solution file shared by writer and reader: the content checksum, spectrum
// and meshing-report JSON, VTK message capture. The checks made before VTK reads a file are in
// solution_file_check.cpp.
#include "io/formats/solution/solution_file_detail.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <vtkLogger.h>
#include <vtkObjectFactory.h>

#include "io/diagnostics.hpp"

namespace relrad::detail {

namespace fs = std::filesystem;

std::uint64_t content_checksum(std::span<const double> points_xyz, std::span<const int> face_ids,
                               std::initializer_list<const Eigen::MatrixXf*> matrices) {
  std::uint64_t hash = 14695981039346656037ull;
  auto add = [&](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
  };
  add(points_xyz.data(), points_xyz.size_bytes());
  add(face_ids.data(), face_ids.size_bytes());
  for (const Eigen::MatrixXf* m : matrices)
    add(m->data(), sizeof(float) * static_cast<std::size_t>(m->size()));
  return hash;
}

std::string hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

nlohmann::json spectrum_to_json(const Spectrum& s) {
  nlohmann::json j;
  j["extension"] = to_string(s.extension());
  switch (s.kind()) {
    case Spectrum::Kind::Uniform:
      j["kind"] = "uniform";
      j["value"] = s.uniform_value();
      break;
    case Spectrum::Kind::Tabulated:
      j["kind"] = "tabulated";
      j["nm"] = s.table_nm();
      j["values"] = s.table_values();
      break;
    case Spectrum::Kind::Blackbody:
      j["kind"] = "blackbody";
      j["temperature_k"] = s.temperature_k();
      j["scale"] = s.scale();
      break;
    case Spectrum::Kind::Srgb:
      j["kind"] = "srgb";
      j["coefficients"] = s.coefficients();
      j["rgb"] = s.rgb();
      j["scale"] = s.scale();
      break;
  }
  return j;
}

nlohmann::json meshing_to_json(const MeshingReport& m) {
  return {{"degenerate_removed", m.degenerate_removed},
          {"duplicates_removed", m.duplicates_removed},
          {"warnings", m.warnings},
          {"edge_min_m", m.edge_min_m},
          {"edge_median_m", m.edge_median_m},
          {"edge_max_m", m.edge_max_m},
          {"edge_within_target", m.edge_within_target}};
}

namespace {

Extension extension_from(const std::string& name) {
  for (Extension e : {Extension::Clamp, Extension::Zero, Extension::Error})
    if (name == to_string(e)) return e;
  throw std::runtime_error("unknown extension policy \"" + name + "\"");
}

template <std::size_t N>
std::array<double, N> fixed(const nlohmann::json& j) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != N) throw std::runtime_error("expected " + std::to_string(N) + " numbers");
  std::array<double, N> a;
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

}  // namespace

Spectrum spectrum_from_json(const nlohmann::json& j) {
  const std::string kind = j.at("kind").get<std::string>();
  const Extension extension = extension_from(j.at("extension").get<std::string>());
  if (kind == "uniform") return Spectrum::uniform(j.at("value").get<double>());
  if (kind == "tabulated")
    return Spectrum::tabulated(j.at("nm").get<std::vector<double>>(),
                               j.at("values").get<std::vector<double>>(), extension);
  if (kind == "blackbody")
    return Spectrum::blackbody(j.at("temperature_k").get<double>(), j.at("scale").get<double>());
  if (kind == "srgb")
    // The stored coefficients are the fit; refitting from rgb could differ in the last bits.
    return Spectrum::srgb_from_coefficients(fixed<3>(j.at("coefficients")),
                                            fixed<3>(j.at("rgb")), extension)
        .scaled(j.at("scale").get<double>());
  throw std::runtime_error("unknown spectrum kind \"" + kind + "\"");
}

MeshingReport meshing_from_json(const nlohmann::json& j) {
  MeshingReport m;
  m.degenerate_removed = j.at("degenerate_removed").get<int>();
  m.duplicates_removed = j.at("duplicates_removed").get<int>();
  m.warnings = j.at("warnings").get<std::vector<std::string>>();
  m.edge_min_m = j.at("edge_min_m").get<double>();
  m.edge_median_m = j.at("edge_median_m").get<double>();
  m.edge_max_m = j.at("edge_max_m").get<double>();
  m.edge_within_target = j.at("edge_within_target").get<double>();
  return m;
}

namespace {

/// VTK's message without its "ERROR: In file, line n" line and "vtkClass (0x...): " prefix.
std::string clean_message(const char* text) {
  std::istringstream lines(text ? text : "");
  std::string line, out;
  while (std::getline(lines, line)) {
    if (line.empty() || line.find(": In ") != std::string::npos) continue;
    const std::size_t prefix = line.find("): ");
    if (line.rfind("vtk", 0) == 0 && prefix != std::string::npos && prefix < 80)
      line = line.substr(prefix + 3);
    out += (out.empty() ? "" : "; ") + line;
  }
  return out;
}

void on_message(vtkObject*, unsigned long event, void* client, void* call) {
  auto* sink = static_cast<VtkMessages*>(client);
  (event == vtkCommand::ErrorEvent ? sink->errors : sink->warnings)
      .push_back(clean_message(static_cast<const char*>(call)));
}

/// Takes what VTK would print for objects without observers (e.g. the zlib compressor).
class CaptureWindow : public vtkOutputWindow {
 public:
  static CaptureWindow* New();
  vtkTypeMacro(CaptureWindow, vtkOutputWindow);
  void DisplayText(const char* text) override {
    if (!sink) return;
    const MessageTypes type = GetCurrentMessageType();
    if (type == MESSAGE_TYPE_ERROR) sink->errors.push_back(clean_message(text));
    else if (type == MESSAGE_TYPE_WARNING || type == MESSAGE_TYPE_GENERIC_WARNING)
      sink->warnings.push_back(clean_message(text));
  }
  VtkMessages* sink = nullptr;
};
vtkStandardNewMacro(CaptureWindow);

std::mutex window_mutex;

}  // namespace

VtkMessages::VtkMessages() : m_lock(window_mutex) {
  m_command = vtkSmartPointer<vtkCallbackCommand>::New();
  m_command->SetCallback(on_message);
  m_command->SetClientData(this);
  m_previous_window = vtkOutputWindow::GetInstance();
  auto window = vtkSmartPointer<CaptureWindow>::New();
  window->sink = this;
  m_window = window;
  vtkOutputWindow::SetInstance(m_window);
  // No getter for the stderr level: the cutoff equals it unless a log file is configured.
  m_previous_verbosity = vtkLogger::GetCurrentVerbosityCutoff();
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

VtkMessages::~VtkMessages() {
  static_cast<CaptureWindow*>(m_window.Get())->sink = nullptr;
  vtkOutputWindow::SetInstance(m_previous_window);
  vtkLogger::SetStderrVerbosity(static_cast<vtkLogger::Verbosity>(m_previous_verbosity));
}

void VtkMessages::observe(vtkObject* object) {
  object->AddObserver(vtkCommand::ErrorEvent, m_command);
  object->AddObserver(vtkCommand::WarningEvent, m_command);
}

void fail_input(const fs::path& file, const std::string& message) {
  Diagnostics d;
  d.error(file.string(), "", message);
  throw InputError(std::move(d));
}

}  // namespace relrad::detail
