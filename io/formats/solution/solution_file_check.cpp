// The checks made before VTK reads a solution file (see check_solution_file): VTK 9.1 trusts
// declared counts and sizes, so a damaged or hostile file must be refused here, in plain words.
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkZLibDataCompressor.h>

#include "io/guards/input_file.hpp"
#include "io/guards/run_files.hpp"
#include "io/diagnostics.hpp"
#include "io/formats/solution/solution_file_detail.hpp"

namespace relrad::detail {

namespace fs = std::filesystem;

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
/// (connectivity: then at_least, when given, gets its section's cell count, one point per cell
/// at the least). Counts are capped so that their products cannot overflow.
std::optional<std::uint64_t> expected_values(const fs::path& file, const std::string& xml,
                                             std::size_t at, std::size_t end,
                                             std::uint64_t* at_least = nullptr) {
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
  if (!tuples && !section.empty() && name == "connectivity" && at_least)
    *at_least = std::min<std::uint64_t>(piece_count(("NumberOf" + section).c_str()), 1ull << 40);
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

/// The end of the XML part at the <AppendedData ...> tag at `appended`, as VTK 9.1 finds the
/// data (vtkXMLDataParser::FindAppendedDataPosition): just past the first byte after the tag's
/// '>' that is not white space, the '_' marker. VTK takes any other byte there as the data's
/// first, so every offset would shift against what the checks below measure (a control byte
/// before the '_' made VTK read a 12 TB block table, found by fuzz_solution): check_arrays
/// refuses a part that does not end in '_'.
std::size_t appended_data_start(const std::string& xml, std::size_t appended) {
  std::size_t at = xml.find('>', appended);
  if (at == std::string::npos) return xml.size();
  for (++at; at < xml.size() && std::isspace(static_cast<unsigned char>(xml[at])); ++at) {
  }
  return std::min(xml.size(), at + 1);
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
  if (appended == std::string::npos) return xml;
  // The tag and the '_' after it may run past the last chunk read: one more is plenty.
  in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  if (in.gcount() > 0) xml.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  xml.resize(appended_data_start(xml, appended));
  return xml;
}


/// Which element may hold which, in the XML of a PolyData file as VTK writes it (ParaView adds
/// InformationKey/Value inside arrays).
bool allowed_in(const std::string& element, const std::string& parent) {
  static const std::map<std::string, std::vector<std::string>> parents = {
      {"VTKFile", {""}},
      {"PolyData", {"VTKFile"}},
      {"AppendedData", {"VTKFile"}},
      {"Piece", {"PolyData"}},
      {"FieldData", {"PolyData", "Piece"}},
      {"PointData", {"Piece"}}, {"CellData", {"Piece"}}, {"Points", {"Piece"}},
      {"Verts", {"Piece"}}, {"Lines", {"Piece"}}, {"Strips", {"Piece"}}, {"Polys", {"Piece"}},
      {"DataArray", {"FieldData", "PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys"}},
      {"Array", {"FieldData", "PointData", "CellData", "Points", "Verts", "Lines", "Strips", "Polys"}},
      {"InformationKey", {"DataArray", "Array"}},
      {"Value", {"InformationKey"}}};
  const auto it = parents.find(element);
  return it != parents.end() &&
         std::find(it->second.begin(), it->second.end(), parent) != it->second.end();
}

/// VTK 9.1 reads every element inside FieldData, PointData, ... as an array and dereferences
/// the null array it makes of anything else (SEGV in ReadXMLInformation for a "<DataArr"
/// element, found by fuzz_solution). So the XML part's nesting is checked up to AppendedData.
void check_structure(const fs::path& file, const std::string& xml) {
  std::vector<std::string> open;
  for (std::size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    if (xml.compare(at, 2, "<?") == 0 || xml.compare(at, 2, "<!") == 0) continue;
    const bool closing = xml.compare(at, 2, "</") == 0;
    const std::size_t from = at + (closing ? 2 : 1);
    std::size_t to = from;
    while (to < xml.size() && (std::isalnum(static_cast<unsigned char>(xml[to])) || xml[to] == '_'))
      ++to;
    const std::string name = xml.substr(from, std::min<std::size_t>(to - from, 40));
    const std::string parent = open.empty() ? "" : open.back();
    if (closing) {
      if (open.empty() || name != parent)
        fail_input(file, "corrupted: </" + name + "> closes <" + parent + ">");
      open.pop_back();
      continue;
    }
    if (!allowed_in(name, parent))
      fail_input(file, "corrupted: unexpected element <" + name + "> in <" + parent + ">");
    if (name == "AppendedData") return;  // raw bytes follow
    // The tag ends at the first '>' outside quotes; "/>" closes it at once.
    bool quoted = false;
    std::size_t end = to;
    for (; end < xml.size() && (quoted || xml[end] != '>'); ++end)
      if (xml[end] == '"') quoted = !quoted;
    if (end >= xml.size()) fail_input(file, "corrupted: the tag <" + name + " is not closed");
    if (xml[end - 1] != '/') open.push_back(name);
    at = end;
  }
}

/// VTK 9.1's XML reader trusts the XML part: it dereferences a null array (SEGV in
/// ReadXMLInformation) for a type it does not know ("Float65", found by fuzz_solution), and its
/// String reader (vtkXMLReader::ReadArrayValues) overruns a heap buffer when a String array's
/// data does not hold NumberOfTuples NUL-terminated values (found by fuzz_solution). So every
/// array is checked against the layout relrad writes: raw appended data, its size matching the
/// declared values, each String array decompressed and its values counted.
void check_arrays(const fs::path& file, std::ifstream& in, std::uintmax_t size) {
  const std::string xml = xml_part(in, size);
  check_structure(file, xml);
  if (xml.find("<AppendedData") != std::string::npos && xml.back() != '_')
    fail_input(file, "corrupted: the appended data does not start with '_' after <AppendedData>");
  // Said first: for another program's file the layout checks below would only confuse.
  if (xml.find("Name=\"relrad_format_version\"") == std::string::npos)
    fail_input(file, not_a_solution_message);
  VtkMessages quiet;  // a failing decompressor reports to VTK's output window: not to stderr
  const std::size_t root = xml.find("<VTKFile"), root_end = xml.find('>', root);
  Appended a;
  a.size = size;
  a.width = attribute(xml, root, root_end, "header_type") == "UInt64" ? 8 : 4;
  a.compressor = compressor_named(file, attribute(xml, root, root_end, "compressor"));
  const std::size_t appended = xml.find("<AppendedData");
  // Only raw appended data (what relrad writes, and ParaView saves by default) is read: VTK 9.1
  // allocates what inline or base64 data declare before checking it (and reads damaged text
  // arrays there out of bounds, found by fuzz_solution), and its headers are measured here.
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
        fail_input(file, "corrupted: a data array has the unknown type \"" + type->substr(0, 40) +
                             "\"");
      const std::string name =
          "the data array \"" + attribute(xml, at, end, "Name").value_or("").substr(0, 40) + "\"";
      // VTK reads an array from the appended data when it has an offset, whatever its format
      // attribute says (an array whose format was erased had its huge block header trusted:
      // fuzz_solution, out of memory).
      if (!raw || !attribute(xml, at, end, "offset"))
        fail_input(file, "corrupted or re-encoded: " + name +
                             " is not in raw appended data, the layout relrad writes and reads; "
                             "save with appended data and base64 encoding off");
      const auto offset = count_of(attribute(xml, at, end, "offset"));
      if (!offset) fail_input(file, "corrupted: " + name + " has no valid offset");
      std::uint64_t at_least = 0;
      const auto values = expected_values(file, xml, at, end, &at_least);
      std::string text;
      const bool is_text = *type == "String";
      const std::uint64_t got = appended_bytes(file, in, a, *offset, is_text ? &text : nullptr);
      const bool text_fits = values &&
                             std::count(text.begin(), text.end(), '\0') == std::ptrdiff_t(*values) &&
                             (text.empty() || text.back() == '\0');
      const bool fits = !values || (is_text ? text_fits
                                            : got == (*type == "Bit" ? (*values + 7) / 8
                                                                     : *values * *bytes));
      if (!fits)
        fail_input(file, "corrupted: " + name + " does not hold the " + std::to_string(*values) +
                             " values it declares");
      // A connectivity array of fewer values than its cells (a zero-block header under 233
      // polygons made VTK read a null block table: SEGV in ReadBlock, found by fuzz_solution).
      if (!values && got < at_least * *bytes)
        fail_input(file, "corrupted: " + name + " holds fewer values than its " +
                             std::to_string(at_least) + " cells need");
    }
  }
  in.clear();
}

}  // namespace

void check_solution_file(const fs::path& file) {
  note_run_input(file, "solution file");
  if (const std::string problem = input_file_problem(file, max_solution_file_bytes, "solution file");
      !problem.empty())
    fail_input(file, problem == "does not exist" ? "the file does not exist" : "the file " + problem);
  std::error_code ec;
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
