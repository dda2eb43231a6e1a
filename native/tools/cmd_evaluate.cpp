// segrefine evaluate MESH --labels A.seg --truth B.seg [C.seg ...]: Princeton metrics of A against each reference.
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "segrefine/mesh_io.h"
#include "segrefine/metrics.h"

namespace segrefine::cli {

int run_evaluate(int argc, char** argv) {
  const CommandSpec command{
      "evaluate",
      "Scores A against each reference with the Princeton Segmentation Benchmark's metrics (lower is better) and "
      "prints JSON: one entry per reference, then the mean over references (CD over those where it is defined).",
      {"MESH"},
      {{"--labels", "A.seg", 1, true, "segmentation to score (one label per face, Princeton .seg)"},
       {"--truth", "B.seg", -1, true, "one or more reference segmentations"}}};
  const ParsedArgs args = parse_args(argc, argv, command);
  if (args.help) return print_help(command);

  const std::string& mesh_path = args.positional[0];
  Vertices V;
  Faces F;
  read_mesh(mesh_path, V, F);
  const std::string labels_path = args.value("--labels");
  const IntVector labels = read_labels(labels_path, F.rows());
  std::vector<SegmentationScores> scores;
  for (const std::string& truth_path : args.options.at("--truth"))
    scores.push_back(evaluate_segmentation(V, F, labels, read_labels(truth_path, F.rows())));

  nlohmann::ordered_json references = nlohmann::ordered_json::array();
  for (std::size_t r = 0; r < scores.size(); ++r) {
    nlohmann::ordered_json entry = {{"truth", args.options.at("--truth")[r]}};
    for (const auto& [name, value] : named_scores(scores[r])) entry[name] = value;
    entry["CD_defined"] = scores[r].cd_defined;
    references.push_back(entry);
  }

  // The mean over references; CD only over the references where it is defined (NaN -> null when none).
  std::vector<std::pair<std::string, double>> mean = named_scores(SegmentationScores{});
  std::vector<int> counted(mean.size(), 0);
  for (const SegmentationScores& s : scores) {
    const auto named = named_scores(s);
    for (std::size_t k = 0; k < named.size(); ++k)
      if (named[k].first != "CD" || s.cd_defined) mean[k].second += named[k].second, ++counted[k];
  }
  nlohmann::ordered_json means;
  for (std::size_t k = 0; k < mean.size(); ++k)
    means[mean[k].first] = counted[k] ? mean[k].second / counted[k] : std::numeric_limits<double>::quiet_NaN();
  means["CD_references"] = counted[0];
  const nlohmann::ordered_json out = {
      {"mesh", mesh_path}, {"faces", F.rows()}, {"labels", labels_path}, {"references", references}, {"mean", means}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace segrefine::cli
