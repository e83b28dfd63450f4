// The relrad command line: one function per subcommand, registered on the main CLI11 app.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace relrad {

/// Exit codes: 0 success, 1 bad input or failed run, 2 command-line usage error (also an
/// output that is an input, is named twice or is not a regular file: FileConflictError).
inline constexpr int exit_ok = 0;
inline constexpr int exit_input_error = 1;
inline constexpr int exit_usage_error = 2;

/// A subcommand's action, run after parsing; returns the exit code.
using CommandAction = std::function<int()>;

/// Each add_*_command registers its options on app and returns the action to run when chosen.
CommandAction add_check_command(CLI::App& app);
CommandAction add_solve_command(CLI::App& app);
CommandAction add_view_command(CLI::App& app);
CommandAction add_probe_command(CLI::App& app);
CommandAction add_fly_command(CLI::App& app);
CommandAction add_export_command(CLI::App& app);

/// Run the whole CLI on argv; returns the process exit code. Never throws.
int run_cli(int argc, char** argv);

}  // namespace relrad
