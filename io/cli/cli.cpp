#include "io/cli/cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "io/diagnostics.hpp"
#include "io/cli/usage_hints.hpp"
#include "io/guards/run_files.hpp"
#include "io/guards/signals.hpp"

namespace relrad {

namespace {

void add_version(CLI::App& app) { app.set_version_flag("--version", "relrad " RELRAD_VERSION); }

/// Every number of a floating-point option must be finite: CLI11 reads "inf", "nan" and
/// "1e999" as doubles, and no relrad option means them. One check for all options, so that a
/// new option cannot forget it.
void refuse_non_finite(const CLI::App& command) {
  for (const CLI::Option* option : command.get_options()) {
    if (option->get_type_name().find("FLOAT") == std::string::npos) continue;
    for (const std::string& result : option->results()) {
      std::stringstream pieces(result);
      for (std::string piece; std::getline(pieces, piece, ',');) {
        char* end = nullptr;
        const double value = std::strtod(piece.c_str(), &end);
        if (end != piece.c_str() && !std::isfinite(value))
          throw CLI::ValidationError(option->get_name(),
                                     "values must be finite numbers, got " + piece);
      }
    }
  }
}

}  // namespace

int run_cli(int argc, char** argv) {
  install_signal_handlers();
  CLI::App app{"relrad: relativistic spectral radiosity for stationary scenes"};
  app.require_subcommand(1);
  add_version(app);
  // Subcommands inherit both: --help shows every option's default (io/cli/usage_hints.hpp).
  app.option_defaults()->always_capture_default();
  app.formatter(std::make_shared<HelpFormatter>());

  std::map<CLI::App*, CommandAction> actions;
  auto add = [&](const char* name, const char* description, auto add_command) {
    CLI::App* sub = app.add_subcommand(name, description);
    add_version(*sub);
    actions[sub] = add_command(*sub);
  };
  add("check", "Validate a scene and print a summary", add_check_command);
  add("solve", "Solve the spectral radiosity of a scene in its rest frame", add_solve_command);
  add("view", "Render what a moving observer sees", add_view_command);
  add("probe", "Trace one viewing direction and print what the observer measures (JSON)",
      add_probe_command);
  add("fly", "Render a fly-through along an observer worldline (frames, fields, logs)", add_fly_command);
  add("export", "Write the interactive browser viewer (DIR/) or a glTF 2.0 binary (.glb)",
      add_export_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A mistyped command or option: name it and the nearest valid one, not only CLI11's text.
    if (const std::string hint = usage_hint(app, {argv + std::min(argc, 1), argv + argc});
        !hint.empty()) {
      std::cerr << "Error: " << hint << "\nRun with --help for more information.\n";
      return exit_usage_error;
    }
    app.exit(e);
    return exit_usage_error;
  }

  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) {
        refuse_non_finite(*sub);
        return action();
      }
  } catch (const CLI::Error& e) {
    std::cerr << "Error: " << e.what() << '\n';
    return exit_usage_error;
  } catch (const FileConflictError& e) {  // an output that is an input, twice, or a device
    std::cerr << "Error: " << e.what() << '\n';
    return exit_usage_error;
  } catch (const InputError& e) {
    e.diagnostics().print(std::cerr);
    return exit_input_error;
  } catch (const std::exception& e) {
    std::cerr << "Error: " << e.what() << '\n';
    return exit_input_error;
  }
  return exit_usage_error;
}

}  // namespace relrad
