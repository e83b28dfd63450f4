// Internals of the solution file shared by writer and reader: the content checksum, spectrum
// and meshing-report JSON, VTK message capture, and the checks made before VTK reads a file.
#include "io/solution_file_detail.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkZLibDataCompressor.h>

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

namespace {

/// The value of attribute key (" key=\"...\"") in xml[begin, end), if present.
std::optional<std::string> attribute(const std::string& xml, std::size_t begin, std::size_t end,
                                     const std::string& key) {
  const std::string pattern = " " + key + "=\"";
  const std::size_t at = xml.find(pattern, begin);
  if (at == std::string::npos || at >= end) return std::nullopt;
  const std::size_t from = at + pattern.size(), close = xml.find('"', from);
  if (close == std::string::npos || close > end) return std::nullopt;
  return xml.substr(from, close - from);
}

/// A non-negative count written in decimal, at most 10^15 (more than any file could hold).
std::optional<std::uint64_t> count_of(const std::optional<std::string>& text) {
  if (!text || text->empty() || text->size() > 15 ||
      !std::all_of(text->begin(), text->end(), [](unsigned char c) { return std::isdigit(c); }))
    return std::nullopt;
  return std::stoull(*text);
}

/// Bytes per value of a VTK XML type name; 0 for "String" and "Bit" (packed differently);
/// nullopt for a type VTK 9.1 does not know (its reader then dereferences a null array).
std::optional<std::size_t> type_size(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"Int8", 1},  {"UInt8", 1},  {"Int16", 2},   {"UInt16", 2},  {"Int32", 4}, {"UInt32", 4},
      {"Int64", 8}, {"UInt64", 8}, {"Float32", 4}, {"Float64", 8}, {"String", 0}, {"Bit", 0}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? std::nullopt : std::optional(it->second);
}

/// The innermost of the PolyData sections open at xml position at ("" if none).
std::string section_at(const std::string& xml, std::size_t at) {
  std::string best;
  std::size_t best_open = 0;
  for (const char* name : {"FieldData", "PointData", "CellData", "Points", "Verts", "Lines",
                           "Strips", "Polys"}) {
    const std::size_t open = xml.rfind(std::string("<") + name, at);
    const std::size_t close = xml.rfind(std::string("</") + name, at);
    if (open != std::string::npos && (close == std::string::npos || close < open) &&
        (best.empty() || open > best_open)) {
      best = name;
      best_open = open;
    }
  }
  return best;
}

/// How many values the reader will expect in the array whose element is xml[at, end): from
/// NumberOfTuples, else from the enclosing <Piece>; nullopt where only the data can tell
/// (connectivity). Counts are capped so that their products cannot overflow.
std::optional<std::uint64_t> expected_values(const fs::path& file, const std::string& xml,
                                             std::size_t at, std::size_t end) {
  const std::string section = section_at(xml, at);
  const auto name = attribute(xml, at, end, "Name");
  const auto components_text = attribute(xml, at, end, "NumberOfComponents");
  const auto components = components_text ? count_of(components_text) : std::optional<std::uint64_t>(1);
  std::optional<std::uint64_t> tuples = count_of(attribute(xml, at, end, "NumberOfTuples"));
  if (!tuples && section == "FieldData")
    fail_input(file, "corrupted: the field data array \"" + name.value_or("").substr(0, 40) +
                         "\" has no valid NumberOfTuples");
  const std::size_t piece = xml.rfind("<Piece", at);
  auto piece_count = [&](const char* key) -> std::uint64_t {
    if (piece == std::string::npos) fail_input(file, "corrupted: a data array outside <Piece>");
    const auto n = count_of(attribute(xml, piece, xml.find('>', piece), key));
    return n ? *n : 0;
  };
  if (!tuples && (section == "PointData" || section == "Points")) tuples = piece_count("NumberOfPoints");
  if (!tuples && section == "CellData")
    tuples = piece_count("NumberOfVerts") + piece_count("NumberOfLines") +
             piece_count("NumberOfStrips") + piece_count("NumberOfPolys");
  if (!tuples && !section.empty() && name == "offsets")
    tuples = piece_count(("NumberOf" + section).c_str());
  if (!tuples) return std::nullopt;
  if (!components || *components == 0 || *components > (1u << 20) || *tuples > (1ull << 40))
    fail_input(file, "corrupted: the data array \"" + name.value_or("").substr(0, 40) +
                         "\" has an impossible size");
  return *tuples * *components;
}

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

/// The layout of the whole file's raw appended data, as declared by <VTKFile>.
struct Appended {
  std::uintmax_t data = 0;  // file position of the byte after '_'
  std::uintmax_t size = 0;  // file size
  int width = 4;            // header_type UInt32 or UInt64, in bytes
  vtkSmartPointer<vtkDataCompressor> compressor;  // null: uncompressed
};

/// The uncompressed bytes of the array at offset (decompressed when content is non-null) and
/// their count. A compressed array starts with a header: block count, block size, last block
/// size (0: full), each block's compressed size; an uncompressed one with its byte count. Each
/// must fit the file, and the uncompressed size may not exceed what zlib can expand the
/// compressed bytes to (at most 1032:1), or VTK allocates and loops over a damaged count.
std::uint64_t appended_bytes(const fs::path& file, std::ifstream& in, const Appended& a,
                             std::uint64_t offset, std::string* content) {
  const std::uintmax_t start = a.data + offset;
  const std::string where = "corrupted: the appended data at offset " + std::to_string(offset);
  if (start >= a.size) fail_input(file, where + " lies past the end of the file");
  if (!a.compressor) {
    const auto bytes = word_at(in, start, a.width);
    if (!bytes || *bytes > a.size - start - a.width) fail_input(file, where + " overruns the file");
    if (content) {
      content->resize(static_cast<std::size_t>(*bytes));
      in.read(content->data(), static_cast<std::streamsize>(*bytes));
    }
    return *bytes;
  }
  const auto blocks = word_at(in, start, a.width), block = word_at(in, start + a.width, a.width),
             last = word_at(in, start + 2 * a.width, a.width);
  bool ok = blocks && block && last && *blocks <= (a.size - start) / a.width && *last <= *block;
  std::vector<std::uint64_t> compressed;
  for (std::uint64_t b = 0; ok && b < *blocks; ++b) {
    const auto c = word_at(in, start + (3 + b) * a.width, a.width);
    ok = c && *c <= a.size;
    if (ok) compressed.push_back(*c);
  }
  const std::uint64_t packed = std::accumulate(compressed.begin(), compressed.end(), 0ull);
  ok = ok && start + (3 + *blocks) * a.width + packed <= a.size;
  const double total = ok && *blocks > 0 ? double(*blocks - 1) * double(*block) +
                                               double(*last ? *last : *block) : 0.0;
  if (!ok || total > 1032.0 * double(packed) + 64.0)
    fail_input(file, where + " has an inconsistent block header");
  if (!content) return static_cast<std::uint64_t>(total);
  if (total > double(1 << 26)) fail_input(file, where + " is a text array of over 64 MiB");
  content->clear();
  std::string in_block, out_block;
  for (std::uint64_t b = 0; b < *blocks; ++b) {
    const std::uint64_t expect = b + 1 == *blocks && *last ? *last : *block;
    in_block.resize(static_cast<std::size_t>(compressed[b]));
    out_block.resize(static_cast<std::size_t>(expect));
    in.read(in_block.data(), static_cast<std::streamsize>(in_block.size()));
    const std::size_t got = a.compressor->Uncompress(
        reinterpret_cast<const unsigned char*>(in_block.data()), in_block.size(),
        reinterpret_cast<unsigned char*>(out_block.data()), out_block.size());
    if (!in || got != expect) fail_input(file, where + " does not decompress");
    *content += out_block;
  }
  return content->size();
}

/// The compressor named by <VTKFile compressor="...">; null for none.
vtkSmartPointer<vtkDataCompressor> compressor_named(const fs::path& file,
                                                    const std::optional<std::string>& name) {
  if (!name) return nullptr;
  if (*name == "vtkZLibDataCompressor") return vtkSmartPointer<vtkZLibDataCompressor>::New();
  if (*name == "vtkLZ4DataCompressor") return vtkSmartPointer<vtkLZ4DataCompressor>::New();
  if (*name == "vtkLZMADataCompressor") return vtkSmartPointer<vtkLZMADataCompressor>::New();
  fail_input(file, "corrupted: unknown compressor \"" + name->substr(0, 40) + "\"");
}

/// The XML part of the file: everything before the raw appended data (at most 64 MiB).
std::string xml_part(std::ifstream& in, std::uintmax_t size) {
  std::string xml, chunk(65536, '\0');
  in.clear();
  in.seekg(0);
  while (xml.size() < size && xml.size() < (1u << 26) && xml.find("<AppendedData") == std::string::npos) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    if (in.gcount() <= 0) break;
    xml.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  const std::size_t appended = xml.find("<AppendedData");
  const std::size_t underscore = xml.find('_', appended);
  xml.resize(std::min(xml.size(), underscore == std::string::npos ? appended : underscore + 1));
  return xml;
}


/// VTK 9.1's XML reader trusts the XML part: it dereferences a null array (SEGV in
/// ReadXMLInformation) for a type it does not know ("Float65", found by fuzz_solution), and its
/// String reader (vtkXMLReader::ReadArrayValues) overruns a heap buffer when a String array's
/// data does not hold NumberOfTuples NUL-terminated values (found by fuzz_solution). So every
/// array is checked against the layout relrad writes: raw appended data, its size matching the
/// declared values, each String array decompressed and its values counted.
void check_arrays(const fs::path& file, std::ifstream& in, std::uintmax_t size) {
  const std::string xml = xml_part(in, size);
  VtkMessages quiet;  // a failing decompressor reports to VTK's output window: not to stderr
  const std::size_t root = xml.find("<VTKFile"), root_end = xml.find('>', root);
  Appended a;
  a.size = size;
  a.width = attribute(xml, root, root_end, "header_type") == "UInt64" ? 8 : 4;
  a.compressor = compressor_named(file, attribute(xml, root, root_end, "compressor"));
  const std::size_t appended = xml.find("<AppendedData");
  // Only raw appended data (what relrad writes) is measured here; a file rewritten by another
  // VTK program (base64 or inline data) gets the type check only.
  const bool raw = appended != std::string::npos &&
                   attribute(xml, appended, xml.find('>', appended), "encoding") == "raw";
  a.data = xml.size();
  const std::size_t arrays_end = std::min(xml.size(), appended);
  for (const char* element : {"<DataArray", "<Array"}) {
    for (std::size_t at = xml.find(element); at < arrays_end; at = xml.find(element, at + 1)) {
      const std::size_t end = std::min(xml.find('>', at), arrays_end);
      const auto type = attribute(xml, at, end, "type");
      const auto bytes = type ? type_size(*type) : std::nullopt;
      if (!type) fail_input(file, "corrupted: a data array has no type attribute");
      if (!bytes)
        fail_input(file, "corrupted: a data array has the unknown type \"" + type->substr(0, 40) + "\"");
      const std::string name = "the data array \"" + attribute(xml, at, end, "Name").value_or("").substr(0, 40) + "\"";
      if (!raw || attribute(xml, at, end, "format") != "appended") continue;
      const auto offset = count_of(attribute(xml, at, end, "offset"));
      if (!offset) fail_input(file, "corrupted: " + name + " has no valid offset");
      const auto values = expected_values(file, xml, at, end);
      std::string text;
      const std::uint64_t got = appended_bytes(file, in, a, *offset, *type == "String" ? &text : nullptr);
      const bool fits = !values || (*type == "String"
          ? std::count(text.begin(), text.end(), '\0') == std::ptrdiff_t(*values) && (text.empty() || text.back() == '\0')
          : got == (*type == "Bit" ? (*values + 7) / 8 : *values * *bytes));
      if (!fits)
        fail_input(file, "corrupted: " + name + " does not hold the " + std::to_string(*values) +
                             " values it declares");
    }
  }
  in.clear();
}

}  // namespace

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
  check_arrays(file, in, size);
}

}  // namespace relrad::detail
