// What the command line tells a user beyond CLI11's own texts: every option's default in
// --help, and the nearest command or option for a mistyped one.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace relrad {

/// Help formatter: each option's description ends with "(default: X)" when it has a default
/// (options registered after always_capture_default() record theirs), instead of CLI11's
/// "TYPE=X" that a long type text hides.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* option) const override;
  std::string make_option_desc(const CLI::Option* option) const override;
};

/// For a command line that CLI11 refused (args: argv without the program name), a line naming
/// the mistyped command or option and the nearest valid one, e.g. `unknown command "sovle";
/// did you mean "solve"?` or `unknown option "--betta" for "relrad view"; did you mean
/// "--beta"?`. Empty when no word of args is an unknown command or option.
std::string usage_hint(const CLI::App& app, const std::vector<std::string>& args);

}  // namespace relrad
