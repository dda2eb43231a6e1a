// segrefine refine MESH --labels IN.seg --out-labels OUT.seg --out-curves OUT.obj --report OUT.json [options]
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "commands.h"
#include "refine_options.h"
#include "segrefine/mesh_io.h"
#include "segrefine/refine.h"
#include "segrefine/report_json.h"

namespace segrefine::cli {
namespace {

// Face ids (whitespace separated) of the initial region: the region is segment 0, the rest unlabelled.
IntVector read_region(const std::string& path, Eigen::Index faces) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the region file");
  IntVector labels = IntVector::Constant(faces, -1);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::string token;
    while (fields >> token) {
      long long id = -1;
      size_t used = 0;
      try {
        id = std::stoll(token, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != token.size() || id < 0 || id >= faces)
        throw std::invalid_argument(path + ":" + std::to_string(number) + ": '" + token + "' is not a face id in 0.." +
                                    std::to_string(faces - 1));
      labels(id) = 0;
    }
  }
  if ((labels.array() == 0).count() == 0) throw std::invalid_argument(path + ": the region has no faces");
  return labels;
}

void write_report(const std::string& path, const RefineResult& result) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot write the report");
  out << report_json(result);
}

}  // namespace

int run_refine(int argc, char** argv) {
  CommandSpec command = {
      "refine",
      "Moves segment boundaries with the geodesic active contour flow (Kaplansky & Tal 2009) and writes the refined "
      "labels, curves and a JSON report.",
      {"MESH"},
      {
          {"--labels", "IN.seg", 1, false, "initial face labels (Princeton .seg; -1 = unlabelled)"},
          {"--region", "FILE", 1, false, "instead of --labels: face ids of an initial region (inside = segment 0)"},
          {"--out-labels", "OUT.seg", 1, false, "refined face labels"},
          {"--out-curves", "OUT.obj", 1, false, "refined boundaries as OBJ polylines"},
          {"--report", "OUT.json", 1, false, "statistics (steps, convergence, timings, energy, topology events)"},
      }};
  for (auto& spec : refine_option_specs()) command.options.push_back(spec);
  const ParsedArgs args = parse_args(argc, argv, command);
  if (args.help) return print_help(command);
  if (args.has("--labels") == args.has("--region"))
    throw std::invalid_argument("give exactly one of --labels and --region");
  const std::string& mesh_path = args.positional[0];
  Vertices V;
  Faces F;
  read_mesh(mesh_path, V, F);
  const IntVector labels = args.has("--labels") ? read_labels(args.value("--labels"), F.rows())
                                                : read_region(args.value("--region"), F.rows());
  const RefineOptions options = parse_refine_options(args, V, F);

  RefineResult result;
  try {
    result = refine(V, F, labels, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(mesh_path + ": " + e.what());
  }
  if (args.has("--out-labels")) write_labels(args.value("--out-labels"), result.face_labels);
  if (args.has("--out-curves")) {
    std::vector<CurvePolyline> polylines;
    for (const auto& c : result.curves.curves) {
      CurvePolyline p;
      p.closed = c.closed;
      p.points.resize(static_cast<Eigen::Index>(c.points.size()), 3);
      for (size_t i = 0; i < c.points.size(); ++i) p.points.row(i) = c.points[i].xyz;
      polylines.push_back(std::move(p));
    }
    write_curves_obj(args.value("--out-curves"), polylines);
  }
  if (args.has("--report")) write_report(args.value("--report"), result);
  const RefineReport& r = result.report;
  std::cout << "refined " << mesh_path << ": " << r.steps << " steps, " << (r.converged ? "converged" : "step cap")
            << ", " << r.curve_count << " curves, energy " << r.energy_before << " -> " << r.energy_after << ", "
            << r.seconds_precompute + r.seconds_flow + r.seconds_output << " s\n";
  if (r.working_faces != F.rows())
    std::cerr << "segrefine: the mesh is too coarse for its segments: refined on " << r.working_faces
              << " faces (its long edges split, the same surface); labels and curves are the input mesh's\n";
  // What changed beyond the boundaries' shape, where a user reading the terminal sees it.
  for (const auto& e : r.events) {
    // The unlabelled rest (-1) is no segment: a balloon growing the segments over all of it is what it is for.
    if (e.label < 0) {
      if (e.kind == "vanished") std::cerr << "segrefine: the segments took all of the unlabelled region\n";
      continue;
    }
    std::cerr << "segrefine: segment " << e.label << " " << e.kind;
    if (e.kind == "split") std::cerr << " into " << e.components_after << " parts";
    if (e.kind == "vanished" && r.vanishing_depth > 0)
      std::cerr << " (a segment at most " << r.vanishing_depth << " deep may; --keep-segments keeps every segment)";
    std::cerr << "\n";
  }
  if (!r.converged)
    std::cerr << "segrefine: warning: stopped at the step cap (" << r.max_steps
              << " steps) before the boundaries settled; the result depends on where it stopped (raise --max-steps "
                 "or use --scheme semi-implicit)\n";
  return 0;
}

}  // namespace segrefine::cli
