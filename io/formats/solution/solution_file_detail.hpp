// Internals shared by the solution file's writer (solution_file.cpp) and reader
// (solution_file_read.cpp). Not for use elsewhere.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <vtkCallbackCommand.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include "radiosity/solution.hpp"

namespace relrad::detail {

/// FNV-1a 64-bit hash of the arrays that cannot be recomputed: points (x y z per vertex, m),
/// face ids (3 vertices, material, surface per face) and the matrices (reflected, emitted,
/// vertex_reflected, column-major). Stored as `content_checksum` so that corruption that VTK's
/// zlib checks miss is still caught; computed from the raw arrays so the reader can check it
/// before rebuilding anything.
std::uint64_t content_checksum(std::span<const double> points_xyz, std::span<const int> face_ids,
                               std::initializer_list<const Eigen::MatrixXf*> matrices);
/// 16 lower-case hex digits.
std::string hex(std::uint64_t value);

/// A spectrum as JSON holding its kind, parameters, table and extension policy, from which
/// spectrum_from_json rebuilds it exactly (doubles round-trip through nlohmann's shortest form).
nlohmann::json spectrum_to_json(const Spectrum& spectrum);
/// Throws std::runtime_error (with what is wrong) for malformed JSON content.
Spectrum spectrum_from_json(const nlohmann::json& json);

nlohmann::json meshing_to_json(const MeshingReport& report);
MeshingReport meshing_from_json(const nlohmann::json& json);

/// What a VTK PolyData file without relrad's format version is told, by the pre-check (before
/// the layout checks, which would only confuse for another program's file) and by the reader.
inline constexpr const char* not_a_solution_message =
    "not a relrad solution file: a VTK PolyData file without the relrad_format_version field";

/// Throws InputError with one error: file, no place, message.
[[noreturn]] void fail_input(const std::filesystem::path& file, const std::string& message);

/// Checks made before VTK sees a file, turning the commonest failures into plain words (missing,
/// empty, not VTK XML, not PolyData, truncated) and refusing what VTK 9.1 would read out of
/// bounds: a data array without a known type; raw appended blocks whose headers are inconsistent
/// (VTK would allocate and loop over whatever a damaged count says) or whose size does not match
/// the values the array declares (tuples x components, or the piece's point and cell counts);
/// String arrays whose decompressed block does not hold exactly the declared number of
/// NUL-terminated values (VTK overruns its buffer on those). Throws InputError.
void check_solution_file(const std::filesystem::path& file);

/// Collects the error and warning messages VTK emits while this object lives, instead of letting
/// VTK print them: observers on the objects passed to observe(), and a capturing output window
/// (installed for the lifetime of this object) for helpers such as the zlib compressor, and
/// vtkLogger's stderr output switched off meanwhile.
/// Messages are cleaned of VTK's "ERROR: In file, line" and "vtkClass (0x...): " prefixes.
class VtkMessages {
 public:
  VtkMessages();
  ~VtkMessages();
  VtkMessages(const VtkMessages&) = delete;
  VtkMessages& operator=(const VtkMessages&) = delete;

  /// Route object's ErrorEvent and WarningEvent here.
  void observe(vtkObject* object);
  /// The observer command itself, for setters such as SetParserErrorObserver.
  vtkCallbackCommand* command() const { return m_command; }

  std::vector<std::string> errors, warnings;

 private:
  std::unique_lock<std::mutex> m_lock;  // the output window is global: one collector at a time
  vtkSmartPointer<vtkCallbackCommand> m_command;
  vtkSmartPointer<vtkOutputWindow> m_previous_window;
  vtkSmartPointer<vtkOutputWindow> m_window;
  int m_previous_verbosity = 0;  // vtkLogger's, which writes errors to stderr by itself
};

}  // namespace relrad::detail
