// The observer file (JSON, the keys of view's observer options) and the rules its values share
// with the command line: one check per value serves both, so a value the file refuses is
// refused on the command line too, and the other way round.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "io/diagnostics.hpp"
#include "view/camera.hpp"

namespace relrad {

/// Rules for single observer values; each returns what is wrong in words ("must be in (0, 180)
/// degrees, got 180") or "" when the value is good. The CLI prefixes the option, the observer
/// file reader the file and JSON pointer.
std::string fov_problem(double degrees);          ///< in (0, 180)
std::string spp_problem(double samples);          ///< an integer in 1..65536
std::string beta_problem(const Eigen::Vector3d& beta);  ///< finite, |beta| < 1
std::string vector_problem(const Eigen::Vector3d& v);   ///< finite
/// A seed written as text: decimal digits only, at most 2^64 - 1 (no sign, no exponent).
std::optional<std::uint64_t> parse_seed(std::string_view text);
inline constexpr const char* seed_rule = "must be an integer in 0..18446744073709551615";
/// "WIDTHxHEIGHT", each side in 1..32768; "" and width, height set, or the problem.
std::string parse_size(const std::string& text, int& width, int& height);
/// The sky's value: uniform radiance (W m^-2 sr^-1 nm^-1), finite and >= 0, or blackbody
/// temperature (K), finite and > 0.
std::string sky_value_problem(const std::string& sky, double value);

/// An observer file's values applied to a CameraSpec, and which keys it set (to name the key
/// when a combination of values is unusable, e.g. up parallel to forward).
struct ObserverFile {
  std::string file;
  std::set<std::string> keys;
};

/// Reads observer JSON text (keys position, beta, look_at, forward, up, fov_deg, size, spp,
/// seed; all optional) into spec. Every problem (syntax, nesting, duplicate or unknown keys,
/// wrong types, values the rules above refuse) is added to diagnostics as name:/pointer.
ObserverFile read_observer_text(std::string_view text, const std::string& name, CameraSpec& spec,
                                Diagnostics& diagnostics);

/// read_observer_text on the file (a bounded, regular file: io/guards/input_file.hpp); throws
/// InputError with every problem.
ObserverFile read_observer_file(const std::filesystem::path& file, CameraSpec& spec);

}  // namespace relrad
