// Shared pieces of the command-line tools: option parsing and messages.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace segrefine::cli {

// One option of a command. value_count: 0 for a flag, 1 for one value, -1 for one or more values (up to the next
// option). The help text follows the value name in --help.
struct OptionSpec {
  std::string name;  // with the leading dashes: "--labels"
  std::string value_name;
  int value_count = 1;
  bool required = false;
  std::string help;
};

// What a command accepts, for parsing and for --help.
struct CommandSpec {
  std::string name;  // "evaluate"
  std::string description;
  std::vector<std::string> positional_names;  // expected positional arguments, in order
  std::vector<OptionSpec> options;
};

// Positional arguments and option values of one command line.
struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> options;
  bool help = false;  // --help or -h was given: print usage, ignore the rest

  bool has(const std::string& name) const { return options.count(name) > 0; }
  // The single value of an option, or fallback when it is absent.
  std::string value(const std::string& name, const std::string& fallback = "") const;
};

// Parses argv[1..argc) (argv[0] is the command name) with CLI11. Throws std::invalid_argument ("unknown option --x",
// "--out needs a value", "missing MESH", ...) on misuse; nothing is checked when --help is given.
ParsedArgs parse_args(int argc, char** argv, const CommandSpec& command);

// Prints the --help text ("usage: segrefine <command> ...", the description, CLI11's list of the options) to stdout
// and returns exit code 0.
int print_help(const CommandSpec& command);

// Whole-string number parsing; errors name the option: "--segments: 'x' is not an integer".
int parse_int(const std::string& option, const std::string& text);
double parse_double(const std::string& option, const std::string& text);

// Collapses a message to one line (stderr reasons must stay one line).
std::string one_line(const std::string& message);

}  // namespace segrefine::cli
