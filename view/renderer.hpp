// Images of what a moving observer sees: camera ray -> inverse aberration -> Embree hit ->
// scene-frame radiance -> observed radiance (Doppler, searchlight) -> CIE XYZ.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mesh/ray_engine.hpp"
#include "view/camera.hpp"
#include "view/scene_view.hpp"
#include "view/view_mode.hpp"

namespace relrad {

/// How to shade. The sky is the background at rest in the scene frame seen by escaping rays:
/// no spectrum means black; otherwise its spectral radiance (W m^-2 sr^-1 nm^-1), transformed
/// like any emitter.
struct ShadingOptions {
  ViewMode mode = ViewMode::Full;
  /// Count scene wavelengths outside the grid as zero instead of failing.
  bool truncate = false;
  std::optional<Spectrum> sky;
  /// Observed wavelengths (nm) at which to report spectral radiance.
  std::vector<double> spectral_nm;
};

/// What the observer measures along one viewing direction.
struct Sample {
  /// Observed CIE XYZ, Y = luminance in cd m^-2.
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  /// Observed total radiance over all wavelengths (Eq. 15 for full), W m^-2 sr^-1.
  double total = 0.0;
  /// Observed spectral radiance at ShadingOptions::spectral_nm, W m^-2 sr^-1 nm^-1.
  std::vector<double> spectral;
};

/// Per-pixel means over the samples, row-major from the top-left pixel.
struct RenderedImage {
  int width = 0, height = 0;
  std::vector<float> xyz;       // 3 per pixel, Y in cd m^-2
  std::vector<float> total;     // 1 per pixel, W m^-2 sr^-1
  std::vector<float> spectral;  // spectral_nm.size() per pixel, W m^-2 sr^-1 nm^-1
  std::vector<double> spectral_nm;
};

/// Shading of hits for one observer speed and mode: owns the per-view colour tables.
class Shader {
 public:
  /// speed: |beta| of the observer (sets the range of D the tables cover).
  Shader(const SceneView& view, double speed, const ShadingOptions& options);
  ~Shader();

  /// The radiance seen along a scene-frame viewing direction whose ray produced `hit`, with
  /// Doppler factor D. Throws WavelengthRangeError if the grid cannot serve D (not truncating).
  Sample shade(const Hit& hit, const Eigen::Vector3d& direction_scene, double doppler) const;
  /// Whether shade() can serve D.
  bool serves(double doppler) const;
  /// Throws the range error for D (with the needed and available ranges).
  void fail_range(double doppler) const;

 private:
  friend RenderedImage render(const SceneView&, const Camera&, const ShadingOptions&,
                              const std::function<void(double)>&);
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// Render the camera's picture of the solution. The film is cut into 16 x 16 pixel tiles shaded
/// in parallel (TBB); each tile casts its rays in 16-wide Embree packets of 4 x 4 pixels (times
/// the samples per pixel). Tiles and packets are fixed by the film alone and every sample is a
/// pure function of the camera's seed, so the result is bitwise the same for any thread count.
/// Throws WavelengthRangeError if a visible surface needs scene wavelengths the grid lacks
/// (unless options.truncate). progress (optional, called from worker threads) receives the
/// finished fraction.
RenderedImage render(const SceneView& view, const Camera& camera, const ShadingOptions& options,
                     const std::function<void(double)>& progress = {});

/// For benchmarks: cast the camera's primary rays exactly as render() does (same tiles, packets
/// and threading, camera sampling included) without shading them. Returns the number of rays
/// that hit a surface.
long long cast_camera_rays(const SceneView& view, const Camera& camera);

}  // namespace relrad
