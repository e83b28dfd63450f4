// Internals of the solution file shared by writer and reader: the content checksum, spectrum
// and meshing-report JSON, VTK message capture, and the checks made before VTK reads a file.
#include "io/solution_file_detail.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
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

namespace {

/// Reads an unsigned integer of width bytes (little-endian, as relrad writes) at pos.
std::optional<std::uint64_t> word_at(std::ifstream& in, std::uintmax_t pos, int width) {
  unsigned char bytes[8] = {};
  in.clear();
  in.seekg(static_cast<std::streamoff>(pos));
  if (!in.read(reinterpret_cast<char*>(bytes), width)) return std::nullopt;
  std::uint64_t value = 0;
  for (int i = width - 1; i >= 0; --i) value = (value << 8) | bytes[i];
  return value;
}

/// Every array of raw appended, compressed data starts with a header: block count, block size,
/// last block size, then each block's compressed size. Each must fit the file, and the
/// uncompressed size may not exceed what zlib can expand the compressed bytes to (at most 1032:1).
void check_appended_blocks(const fs::path& file, std::ifstream& in, std::uintmax_t size) {
  std::string xml(static_cast<std::size_t>(std::min<std::uintmax_t>(size, 1 << 24)), '\0');
  in.seekg(0);
  in.read(xml.data(), static_cast<std::streamsize>(xml.size()));
  const std::size_t appended = xml.find("<AppendedData encoding=\"raw\"");
  const std::size_t underscore = xml.find('_', appended);
  if (appended == std::string::npos || underscore == std::string::npos ||
      xml.find("compressor=\"vtkZLibDataCompressor\"") > appended)
    return;  // not the raw compressed layout relrad writes: VTK alone judges it
  const int width = xml.find("header_type=\"UInt64\"") < appended ? 8 : 4;
  const std::uintmax_t data = underscore + 1;
  for (std::size_t at = xml.find(" offset=\""); at < appended; at = xml.find(" offset=\"", at + 1)) {
    const std::uintmax_t start = data + std::strtoull(xml.c_str() + at + 9, nullptr, 10);
    const auto blocks = word_at(in, start, width), block = word_at(in, start + width, width),
               last = word_at(in, start + 2 * width, width);
    bool ok = blocks && block && last && *blocks <= (size - start) / width && *last <= *block;
    std::uint64_t compressed = 0;
    for (std::uint64_t b = 0; ok && b < *blocks; ++b) {
      const auto c = word_at(in, start + (3 + b) * width, width);
      ok = c && *c <= size;
      if (ok) compressed += *c;
    }
    ok = ok && start + (3 + *blocks) * width + compressed <= size;
    const double expanded =
        ok && *blocks > 0 ? double(*blocks - 1) * double(*block) + double(*last) : 0.0;
    if (!ok || expanded > 1032.0 * double(compressed) + 64.0)
      fail_input(file, "corrupted: the compressed data at offset " +
                           std::to_string(start - data) + " has an inconsistent block header");
  }
}

}  // namespace

void fail_input(const fs::path& file, const std::string& message) {
  Diagnostics d;
  d.error(file.string(), "", message);
  throw InputError(std::move(d));
}

/// VTK 9.1's XML reader dereferences a null array (SEGV in ReadXMLInformation) when a
/// <DataArray> or <Array> names a type it does not know (found by fuzz_solution: "Float65"), so
/// the XML part is checked first. The writer uses only these types.
void check_array_types(const fs::path& file, std::istream& in, std::uintmax_t size) {
  static const std::set<std::string> known = {"Int8",   "UInt8",  "Int16",   "UInt16",
                                              "Int32",  "UInt32", "Int64",   "UInt64",
                                              "Float32", "Float64", "String", "Bit"};
  // The XML part ends where the raw appended data begins (or at the end of the file).
  std::string xml;
  std::string chunk(65536, '\0');
  in.clear();
  in.seekg(0);
  while (xml.size() < size && xml.find("<AppendedData") == std::string::npos) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    if (in.gcount() <= 0) break;
    xml.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  xml.resize(std::min(xml.size(), xml.find("<AppendedData")));
  for (const char* element : {"<DataArray", "<Array"}) {
    for (std::size_t at = xml.find(element); at != std::string::npos; at = xml.find(element, at + 1)) {
      const std::size_t end = xml.find('>', at);
      const std::size_t type = xml.find(" type=\"", at);
      if (type == std::string::npos || type > end) continue;
      const std::size_t close = xml.find('"', type + 7);
      const std::string name = xml.substr(type + 7, close == std::string::npos ? 0 : close - type - 7);
      if (!known.count(name))
        fail_input(file, "corrupted: a data array has the unknown type \"" + name.substr(0, 40) +
                             "\"");
    }
  }
  in.clear();
}

void check_solution_file(const fs::path& file) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) fail_input(file, "the file does not exist");
  if (!fs::is_regular_file(status)) fail_input(file, "not a regular file");
  const auto size = fs::file_size(file, ec);
  if (ec || size == 0) fail_input(file, "the file is empty");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail_input(file, "cannot open it for reading");
  std::string head(static_cast<std::size_t>(std::min<std::uintmax_t>(size, 4096)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (head.find("<VTKFile") == std::string::npos)
    fail_input(file, "not a VTK XML file (no <VTKFile> element at its start); expected a relrad "
               "solution (.vtp) written by `relrad solve`");
  if (head.find("type=\"PolyData\"") == std::string::npos)
    fail_input(file, "a VTK XML file, but not PolyData (.vtp); expected a relrad solution");
  const std::uintmax_t tail_size = std::min<std::uintmax_t>(size, 256);
  std::string tail(static_cast<std::size_t>(tail_size), '\0');
  in.seekg(static_cast<std::streamoff>(size - tail_size));
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  tail.erase(tail.find_last_not_of(" \t\r\n") + 1);
  if (tail.size() < 10 || tail.compare(tail.size() - 10, 10, "</VTKFile>") != 0)
    fail_input(file, "truncated: it does not end with </VTKFile> (was writing or copying it "
               "interrupted?)");
  check_array_types(file, in, size);
  check_appended_blocks(file, in, size);
}

}  // namespace relrad::detail
