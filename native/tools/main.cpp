// segrefine: command-line entry point. Dispatches to the subcommands of commands.h.
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "cli_common.h"
#include "commands.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

// One line per subcommand.
const Command kCommands[] = {
    {"refine", segrefine::cli::run_refine, "refine a segmentation: labels, curves through faces, JSON report"},
    {"segment", segrefine::cli::run_segment, "automatic initial segmentation (CGAL shape diameter function)"},
    {"evaluate", segrefine::cli::run_evaluate, "Princeton benchmark metrics against reference segmentations, JSON"},
    {"cut", segrefine::cli::run_cut,
     "refine, then cut the mesh along the curves: labelled mesh and one mesh per segment"},
};

void print_usage(std::FILE* to) {
  std::fprintf(to, "usage: segrefine COMMAND [options]   (segrefine COMMAND --help for its options)\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(to, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    const std::string prefix = std::string("segrefine ") + c.name + ": ";
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s%s\n", prefix.c_str(), segrefine::cli::one_line(e.what()).c_str());
      return 2;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "%sout of memory\n", prefix.c_str());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%sinternal error: %s\n", prefix.c_str(), segrefine::cli::one_line(e.what()).c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "segrefine: unknown command '%s' (segrefine --help lists them)\n", name.c_str());
  return 2;
}
