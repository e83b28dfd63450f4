// Accuracy against a reference: points on the scene's surfaces with their reflected radiosity
// (a path-traced reference written by tests/bench/make_reference.cpp, format below), a relrad
// Solution evaluated at the same points, and the error measures of tests/bench/bench_accuracy.cpp
// and tests/accuracy/.
//
// Reference CSV, exactly:
//   # relrad path-traced reference (tests/bench/make_reference.cpp)
//   # scene: tests/scenes/cornell_rgb.json
//   # points: N, paths_per_point: P, seed: S, total_paths: T, seconds: X
//   # noise_rel_l2: 0.0015
//   # bins: B
//   # bin_edges_nm: e0 e1 ... eB
//   surface,x_m,y_m,z_m,nx,ny,nz,weight_m2,edge_m,rel_se,lit,clear_m,B0,...,B<B-1>
//   floor,0.1234567,0,0.2,0,1,0,1.2e-5,0.07,0.0021,1,0.09,0.12,0.11,0.05
// One row per point on a non-emitting surface: its PatchMesh surface name, position (m), front
// normal, weight_m2 (its share of the surface's area), edge_m (distance to the nearest boundary
// edge of its surface, m; "inf" for a closed surface, which has none), rel_se (relative
// standard error of its bin-summed value), lit (the unoccluded share of its direct irradiance:
// 1 fully lit, 0 in full shadow or facing no emitter, between in a penumbra), clear_m (distance
// to the nearest other surface, m; "inf" when none) and the reflected radiosity per bin,
// W m^-2 nm^-1 (bin averages, as Solution::reflected). Files without lit and clear_m (the
// column line goes from rel_se to B0) are read too; their points have no smooth parts.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "radiosity/solution.hpp"

namespace relrad {

class SceneView;

/// A reference file that cannot be used; what() is "file:line: message" (no line when the whole
/// file is meant).
class ReferenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReferencePoint {
  std::string surface;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, front side
  double weight_m2 = 0.0;
  double edge_m = 0.0;
  double rel_se = 0.0;
  double lit = std::numeric_limits<double>::quiet_NaN();      // NaN: the file has no lit column
  double clear_m = std::numeric_limits<double>::quiet_NaN();  // NaN: the file has no clear_m
  Eigen::VectorXd reflected;  // bins, W m^-2 nm^-1
  int line = 0;               // line in the file (1-based), for messages
};

struct ReferenceFile {
  std::string file;  // as named to the reader, for messages
  /// The comment lines before the column line, "#" and one space stripped, in order; "key: value"
  /// parts are also in header (first comment line: the provenance, kept whole).
  std::vector<std::string> comments;
  struct HeaderEntry {
    std::string key, value;
    int line = 0;
  };
  std::vector<HeaderEntry> header;
  /// "noise_rel_l2": the reference's own relative L2 noise; NaN when the file does not say.
  double noise_rel_l2 = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> bin_edges_nm;
  std::vector<ReferencePoint> points;
  /// The file has the lit and clear_m columns.
  bool has_surroundings = false;

  int bins() const { return static_cast<int>(bin_edges_nm.size()) - 1; }
  /// Bin widths, nm.
  Eigen::VectorXd bin_widths() const;
  /// A header value ("" when absent) and its line (0 when absent).
  std::string value(const std::string& key) const;
  int line_of(const std::string& key) const;
};

/// Read and check a reference CSV (format above): required header keys bins and bin_edges_nm
/// (bins + 1 increasing positive numbers), the exact column line, every row complete and finite
/// (edge_m may be inf),
/// |normal| = 1 within 1e-3, weight_m2 > 0, edge_m, rel_se and every B_b >= 0, and as many rows
/// as "points:" says when given. Throws ReferenceError naming file:line.
ReferenceFile read_reference(const std::filesystem::path& file);
ReferenceFile parse_reference(std::istream& in, const std::string& name);

/// Write points in the same format: comments first (the first line is the provenance), then the
/// points (9 significant digits). Throws std::runtime_error when the file cannot be written.
void write_reference(const std::filesystem::path& file, const ReferenceFile& reference);

/// Throws ReferenceError unless the reference's bins are the grid's (same count, every edge
/// within 1e-4 relative: a 6-digit print is good to 5e-6, and neighbouring grids of interest
/// differ by whole percent).
void check_grid(const ReferenceFile& reference, const WavelengthGrid& grid);

/// The solution at the reference points, each points x bins in W m^-2 nm^-1.
struct PointValues {
  Eigen::MatrixXd element;  // Solution::reflected of the face under the point
  Eigen::MatrixXd view;     // the vertex reconstruction there (relrad view's value, x pi)
  std::vector<int> face;
  /// Per point, how its face was found: 0 the short ray, 1 the longer ray, 2 the nearest face,
  /// 3 the nearest face after a ray hit another surface; and the distance from the point to
  /// where it was evaluated on that face, m.
  std::vector<int> found_by;
  std::vector<double> distance_m;
  /// How the faces were found, beyond the short ray: a longer ray, or the nearest face of the
  /// point's surface (both rays missed, or hit another surface).
  int longer_ray = 0;
  int nearest_face = 0;
  int other_surface = 0;  // of nearest_face: the rays hit a face of another surface
};

/// Locate each point's face by a ray from x + 1e-5 m n toward -n (t up to 2e-5 m: well inside
/// the 0.1 mm between the Cornell lamp and the ceiling), then from x + 5e-5 m n up to 1e-4 m,
/// then the nearest face of its surface; throws ReferenceError when a point names a surface the
/// mesh does not have (matched exactly, or as the part after "shape:" of one mesh surface).
PointValues evaluate_at_points(const SceneView& view, const ReferenceFile& reference);

/// Points with edge_m at least this far (m) from their surface's boundary: the interior.
inline constexpr double smooth_interior_edge_m = 0.05;

/// A point of the smooth parts: in the interior, as far from every other surface (no contact,
/// overlay or corner nearby), and fully lit or in full shadow (no penumbra). False when the
/// file has no lit and clear_m columns.
bool is_smooth(const ReferencePoint& p);

/// e = sqrt(sum_k w_k sum_b width_b (S_kb - R_kb)^2 / sum_k w_k sum_b width_b R_kb^2) over the
/// points k with edge_m >= min_edge_m (w_k = weight_m2, width_b in nm). NaN if none.
double relative_l2_error(const ReferenceFile& reference, const Eigen::MatrixXd& values,
                         double min_edge_m = 0.0);
/// The same over the points for which keep(point) holds.
double relative_l2_error(const ReferenceFile& reference, const Eigen::MatrixXd& values,
                         const std::function<bool(const ReferencePoint&)>& keep);

/// Per reference surface: area-weighted means of the bin-summed value sum_b width_b B_b (W m^-2).
struct SurfaceBias {
  std::string surface;
  int points = 0;
  double weight_m2 = 0.0;
  double reference_w_m2 = 0.0, solver_w_m2 = 0.0;
  /// relative_l2_error over the surface's smooth points (is_smooth); NaN when it has none.
  double smooth_error = std::numeric_limits<double>::quiet_NaN();
  int smooth_points = 0;
  double ratio() const { return solver_w_m2 / reference_w_m2; }
};
std::vector<SurfaceBias> surface_bias(const ReferenceFile& reference,
                                      const Eigen::MatrixXd& values);
/// The surface whose ratio is farthest from 1 (by |log ratio|); surfaces must not be empty.
const SurfaceBias& worst_surface(const std::vector<SurfaceBias>& surfaces);

/// A stand-in reference for development (NOT path-traced): count points spread area-uniformly
/// over the non-emitting surfaces of view's solution (per surface in proportion to its area,
/// seeded), valued by the solution's vertex reconstruction (SelfValues::View, the smoother and
/// so the better stand-in) or its element values; rel_se 0, edge_m from the mesh's boundary and
/// crease edges. Its comments name it a self reference.
enum class SelfValues { View, Element };
ReferenceFile sample_self_reference(const SceneView& view, int count, unsigned seed,
                                    const std::string& scene_name, const std::string& settings,
                                    SelfValues values = SelfValues::View);

/// Write, per point, the reference and both solver values as bin sums (W m^-2) and the face.
void write_point_values(const std::filesystem::path& file, const ReferenceFile& reference,
                        const PointValues& values);

}  // namespace relrad
