// segrefine segment MESH --segments K [--smoothing L] --out OUT.seg: CGAL shape diameter function segmentation.
#include <iostream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "segrefine/mesh_io.h"
#include "segrefine/sdf_segmentation.h"

namespace segrefine::cli {

int run_segment(int argc, char** argv) {
  const CommandSpec command{
      "segment",
      "Automatic initial segmentation with CGAL's shape diameter function: K clusters of SDF values, split into "
      "connected segments. The mesh must be a consistently oriented triangle mesh.",
      {"MESH"},
      {{"--segments", "K", 1, false,
        "number of SDF clusters, 1 to " + std::to_string(kMaxSdfClusters) +
            ", default 5 (segments are their connected parts; at most the mesh's distinct SDF values)"},
       {"--smoothing", "L", 1, false, "graph-cut smoothing lambda in [0, 1], default 0.26 (CGAL's)"},
       {"--out", "OUT.seg", 1, true, "where to write the face labels (Princeton .seg)"}}};
  const ParsedArgs args = parse_args(argc, argv, command);
  if (args.help) return print_help(command);
  const int clusters = parse_int("--segments", args.value("--segments", "5"));
  const double smoothing = parse_double("--smoothing", args.value("--smoothing", "0.26"));
  if (clusters < 1 || clusters > kMaxSdfClusters)
    throw std::invalid_argument("--segments: must lie in [1, " + std::to_string(kMaxSdfClusters) + "], got " +
                                std::to_string(clusters));
  if (smoothing < 0 || smoothing > 1) throw std::invalid_argument("--smoothing: must lie in [0, 1]");

  Vertices V;
  Faces F;
  read_mesh(args.positional[0], V, F);
  IntVector labels;
  int clusters_used = clusters;
  try {
    labels = segment_sdf(V, F, clusters, smoothing, &clusters_used);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(args.positional[0] + ": " + e.what());
  }
  const std::string out_path = args.value("--out");
  write_labels(out_path, labels);
  const std::set<int> segments(labels.data(), labels.data() + labels.size());
  std::cout << "wrote " << out_path << ": " << segments.size() << " segments over " << F.rows() << " faces";
  if (clusters_used < clusters)
    std::cout << " (" << clusters_used << " clusters, not " << clusters << ": the mesh has only " << clusters_used
              << " distinct SDF values)";
  std::cout << '\n';
  return 0;
}

}  // namespace segrefine::cli
