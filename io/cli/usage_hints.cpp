#include "io/cli/usage_hints.hpp"

#include "io/formats/json/json_checks.hpp"

namespace relrad {

std::string HelpFormatter::make_option_opts(const CLI::Option* option) const {
  std::string out;
  if (option->get_type_size() == 0) return out;  // a flag: no value, no default
  if (!option->get_type_name().empty()) out += " " + get_label(option->get_type_name());
  if (option->get_expected_max() == CLI::detail::expected_max_vector_size)
    out += " ...";
  else if (option->get_expected_min() > 1)
    out += " x " + std::to_string(option->get_expected());
  if (option->get_required()) out += " " + get_label("REQUIRED");
  return out;
}

std::string HelpFormatter::make_option_desc(const CLI::Option* option) const {
  std::string text = option->get_description();
  const std::string value = option->get_default_str();
  // Flags, required values and vectors without a default ("[]") show none.
  if (option->get_type_size() != 0 && !option->get_required() && !value.empty() && value != "[]")
    text += " (default: " + value + ")";
  return text;
}

namespace {

/// Every name of the subcommand's options, with their dashes ("--beta", "-o").
std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
    for (const std::string& name : option->get_snames()) names.push_back("-" + name);
  }
  return names;
}

std::string quoted_suggestion(const std::string& word, const std::vector<std::string>& names) {
  const std::string best = nearest_name(word, names);
  return best.empty() ? "" : "; did you mean \"" + best + "\"?";
}

}  // namespace

std::string usage_hint(const CLI::App& app, const std::vector<std::string>& args) {
  if (args.empty() || args[0].empty() || args[0][0] == '-') return "";
  const CLI::App* command = nullptr;
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands({})) {
    commands.push_back(sub->get_name());
    if (sub->get_name() == args[0]) command = sub;
  }
  if (!command) {
    std::string all;
    for (const std::string& c : commands) all += (all.empty() ? "" : ", ") + c;
    const std::string hint = quoted_suggestion(args[0], commands);
    return "unknown command \"" + args[0] + "\"" + (hint.empty() ? "; the commands are " + all : hint);
  }
  const std::vector<std::string> names = option_names(*command);
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& word = args[i];
    if (word == "--") break;
    if (word.size() < 2 || word[0] != '-' || (word[1] >= '0' && word[1] <= '9') || word[1] == '.')
      continue;  // a value, or a negative number
    const std::string name = word.substr(0, word.find('='));
    if (name.size() == 2 && name[1] != '-') continue;  // -q, -o: CLI11's own message names them
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    return "unknown option \"" + name + "\" for \"relrad " + command->get_name() + "\"" +
           quoted_suggestion(name, names);
  }
  return "";
}

}  // namespace relrad
