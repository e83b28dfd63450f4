// Observer-dependent files for ParaView: per-patch fields and the apparent mesh as VTK XML
// PolyData (.vtp), and .pvd collections that put a sequence of them on ParaView's time slider.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "view/apparent_mesh.hpp"
#include "view/camera.hpp"
#include "view/observer_fields.hpp"
#include "view/tonemap.hpp"

namespace relrad {

/// Name-value pairs stored as string field data (one vtkStringArray each).
using FieldMetadata = std::vector<std::pair<std::string, std::string>>;

/// When a file was seen: the observer's proper time (s) of a fly-through frame, written as the
/// TimeValue field array that ParaView reads as the dataset's time; empty for a single view.
struct FileTime {
  std::optional<double> proper_time_s;
};

/// Write the patch mesh (scene frame, m) with the fields as cell data: display_srgb (8-bit sRGB
/// through tone: what the PNG of this view shows, for ParaView with Map Scalars off), doppler,
/// luminance (cd m^-2), xyz (X, Y, Z), linear_srgb (R, G, B; absolute, cd m^-2 scale),
/// rest_luminance (cd m^-2), gain (NaN on black patches), visible (0/1), distance (m),
/// apparent_distance (m), direction_observer; the patch's material and surface index. Field
/// data: observer_position_m, observer_time_s, observer_beta, observer_gamma,
/// camera_forward/right/up (S'), camera_vertical_fov_deg, tone_exposure, tone_curve, TimeValue
/// (if time has one), units, and metadata. Binary appended, zlib-compressed, written atomically;
/// throws OutputError on failure.
void write_fields(const std::filesystem::path& file, const PatchMesh& mesh,
                  const ObserverFields& fields, const Camera& camera, const ToneSettings& tone,
                  const FileTime& time, const FieldMetadata& metadata);

/// Write the apparent mesh: points in the observer's coordinates (m; see ApparentMesh), point
/// data scene_position (m); cell data, as in the fields file, each triangle the mean of its
/// corners: display_srgb (8-bit, through tone), linear_srgb, xyz, luminance (cd m^-2),
/// doppler, and its patch and level; field data as write_fields plus "axes" (how to place a
/// ParaView camera).
void write_apparent_mesh(const std::filesystem::path& file, const ApparentMesh& mesh,
                         const Camera& camera, const ToneSettings& tone, const FileTime& time,
                         const FieldMetadata& metadata);

/// One dataset of a .pvd collection: its time (here the observer's proper time, s) and file
/// name relative to the .pvd's folder.
struct CollectionEntry {
  double timestep = 0.0;
  std::string file;
};

/// Write a ParaView collection (.pvd) listing the entries in order, atomically. Times are
/// printed with 17 significant digits, so the file is a pure function of the entries.
void write_pvd(const std::filesystem::path& file, const std::vector<CollectionEntry>& entries);

/// What `view` and `fly` write beside an image: the fields (if fields_file is not empty) and
/// the apparent mesh (if apparent_file is not empty) of camera's observer, computed with a
/// Shader for shading and coloured through tone (its exposure, per cd m^-2, and curve; its
/// quantity is ignored: the display colours are colours).
void write_observer_files(const SceneView& view, const Camera& camera,
                          const ShadingOptions& shading, const ToneSettings& tone,
                          const std::filesystem::path& fields_file,
                          const std::filesystem::path& apparent_file, const FieldMetadata& metadata,
                          const ApparentMeshOptions& options = {}, const FileTime& time = {});

}  // namespace relrad
