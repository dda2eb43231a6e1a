#include "cli_common.h"

#include <CLI/CLI.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

namespace segrefine::cli {
namespace {

bool looks_like_option(const std::string& arg) { return arg.size() > 1 && arg[0] == '-' && !std::isdigit(arg[1]); }

// "usage: segrefine refine MESH [--labels IN.seg] ...", then the description: CLI11 lays out the options.
class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(const CommandSpec& command) : command_(command) { column_width(26); }
  std::string make_description(const CLI::App*) const override { return ""; }
  std::string make_positionals(const CLI::App*) const override { return ""; }  // named in the usage line
  std::string make_usage(const CLI::App*, std::string) const override {
    std::string out = "usage: segrefine " + command_.name;
    for (const auto& name : command_.positional_names) out += " " + name;
    for (const auto& spec : command_.options) {
      out += " " + std::string(spec.required ? "" : "[") + spec.name;
      if (spec.value_count != 0) out += " " + spec.value_name + (spec.value_count < 0 ? " [...]" : "");
      out += spec.required ? "" : "]";
    }
    return out + "\n\n" + command_.description + "\n";
  }

 private:
  const CommandSpec& command_;
};

// The values each occurrence of an option received, in order: CLI11 calls back once per occurrence.
using Occurrences = std::map<std::string, std::vector<std::vector<std::string>>>;

// Every option takes from zero values up, so that CLI11 never consumes a following option as a value nor stops on
// a missing one: the checks below say what is wrong in this tool's words.
std::unique_ptr<CLI::App> make_app(const CommandSpec& command, Occurrences& seen) {
  auto app = std::make_unique<CLI::App>(command.description, "segrefine " + command.name);
  app->formatter(std::make_shared<HelpFormatter>(command));
  app->set_help_flag("-h,--help", "this text");
  app->allow_extras();  // unknown options and extra arguments: remaining(), refused below
  const auto record = [&seen](const std::string& name) {
    return [&seen, name](const CLI::results_t& values) {
      seen[name].push_back(values);
      return true;
    };
  };
  for (const auto& name : command.positional_names) app->add_option(name, record(name))->expected(1)->type_name("");
  for (const auto& spec : command.options) {
    CLI::Option* option = app->add_option(spec.name, record(spec.name), spec.help)->trigger_on_parse();
    if (spec.value_count == 0)
      option->expected(0)->type_name("");
    else
      option->expected(0, spec.value_count < 0 ? -1 : 1)
          ->allow_extra_args(spec.value_count < 0)
          ->type_name(spec.value_name);
  }
  return app;
}

}  // namespace

std::string ParsedArgs::value(const std::string& name, const std::string& fallback) const {
  const auto it = options.find(name);
  return it == options.end() || it->second.empty() ? fallback : it->second.front();
}

ParsedArgs parse_args(int argc, char** argv, const CommandSpec& command) {
  Occurrences seen;
  const auto app = make_app(command, seen);
  ParsedArgs parsed;
  try {
    app->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    parsed.help = true;
    return parsed;
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument(e.what());
  }
  const std::vector<std::string> extra = app->remaining();
  for (const std::string& arg : extra)
    if (looks_like_option(arg))
      throw std::invalid_argument("unknown option " + arg.substr(0, arg.find('=')) + " (see --help)");
  for (const auto& spec : command.options) {
    const auto it = seen.find(spec.name);
    if (it == seen.end()) continue;
    if (it->second.size() > 1) throw std::invalid_argument(spec.name + " given twice");
    std::vector<std::string> values = it->second.front();
    if (spec.value_count == 0) {
      // CLI11 records a bare flag as "true" and --flag=x as "x".
      if (values != std::vector<std::string>{"true"}) throw std::invalid_argument(spec.name + " takes no value");
      values.clear();
    } else if (values.empty() || values == std::vector<std::string>{""}) {
      throw std::invalid_argument(spec.name + " needs a value (" + spec.value_name + ")");
    }
    parsed.options[spec.name] = values;
  }
  if (!extra.empty()) throw std::invalid_argument("unexpected argument '" + extra.front() + "' (see --help)");
  for (const auto& name : command.positional_names) {
    if (!seen.count(name)) throw std::invalid_argument("missing " + name + " (see --help)");
    parsed.positional.push_back(seen.at(name).front().front());
  }
  for (const auto& spec : command.options)
    if (spec.required && !parsed.has(spec.name))
      throw std::invalid_argument("missing " + spec.name + " " + spec.value_name + " (see --help)");
  return parsed;
}

int print_help(const CommandSpec& command) {
  Occurrences unused;
  std::fputs(make_app(command, unused)->help().c_str(), stdout);
  return 0;
}

int parse_int(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') throw std::invalid_argument(option + ": '" + text + "' is not an integer");
  if (errno == ERANGE || value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    throw std::invalid_argument(option + ": " + text + " is out of range");
  return static_cast<int>(value);
}

double parse_double(const std::string& option, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value))
    throw std::invalid_argument(option + ": '" + text + "' is not a finite number");
  return value;
}

std::string one_line(const std::string& message) {
  std::string out = message;
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace segrefine::cli
