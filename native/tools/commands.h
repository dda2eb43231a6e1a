// Subcommands of the `segrefine` executable (usage and formats: README.md, "Command line"). Each receives its own
// name as argv[0] followed by its arguments and returns the process exit code: 0 on success, 2 on bad input (it
// throws std::invalid_argument with a one-line reason, which main prints). Register a new one with one line in
// main.cpp.
#pragma once

namespace segrefine::cli {

int run_evaluate(int argc, char** argv);
int run_segment(int argc, char** argv);
int run_refine(int argc, char** argv);
int run_cut(int argc, char** argv);

}  // namespace segrefine::cli
