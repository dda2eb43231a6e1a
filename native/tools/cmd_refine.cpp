// segrefine refine MESH --labels IN.seg --out-labels OUT.seg --out-curves OUT.obj --report OUT.json [options]
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "commands.h"
#include "segrefine/mesh_io.h"
#include "segrefine/refine.h"

namespace segrefine::cli {
namespace {

// One "r g b" line per vertex (or per face corner), sRGB in [0, 1].
Colours read_colours(const std::string& path, Eigen::Index expected, const char* per) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the colour file");
  std::vector<Vec3> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    // strtod, not operator>>, so that "nan" and "inf" are read and then rejected as out of range.
    std::istringstream fields(line);
    std::vector<std::string> tokens{std::istream_iterator<std::string>(fields), std::istream_iterator<std::string>()};
    Vec3 c;
    bool numbers = tokens.size() == 3;
    for (size_t k = 0; numbers && k < 3; ++k) {
      char* end = nullptr;
      c(k) = std::strtod(tokens[k].c_str(), &end);
      numbers = end && *end == '\0';
    }
    if (!numbers)
      throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected three numbers 'r g b'");
    for (int k = 0; k < 3; ++k)
      if (!(c(k) >= 0 && c(k) <= 1))
        throw std::invalid_argument(path + ":" + std::to_string(number) + ": colour values must lie in [0, 1]");
    rows.push_back(c);
  }
  if (static_cast<Eigen::Index>(rows.size()) != expected)
    throw std::invalid_argument(path + ": " + std::to_string(rows.size()) + " colours for " +
                                std::to_string(expected) + " " + per);
  Colours colours(expected, 3);
  for (size_t i = 0; i < rows.size(); ++i) colours.row(i) = rows[i];
  return colours;
}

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
  const RefineReport& r = result.report;
  JsonWriter json(out);
  json.begin_object();
  json.key("steps").value(r.steps).key("max_steps").value(r.max_steps).key("converged").value(r.converged);
  json.key("reason").value(r.reason);
  // CPU seconds of the engine's thread; steps, reinitialise and periods are the parts of flow.
  json.key("seconds").begin_object().key("precompute").value(r.seconds_precompute).key("flow").value(r.seconds_flow);
  json.key("steps").value(r.seconds_steps).key("reinitialise").value(r.seconds_reinitialise);
  json.key("periods").value(r.seconds_periods).key("bare_product").value(r.seconds_bare_product);
  json.key("output").value(r.seconds_output).key("search").value(r.seconds_search).end_object();
  json.key("search").begin_object().key("tubes").value(r.search_tubes);
  json.key("faces_changed").value(r.search_faces_changed).key("sweeps").value(r.search_sweeps);
  json.key("fidelity").value(r.fidelity).end_object();
  json.key("band_size").value(r.band_size).key("max_band_size").value(r.max_band_size);
  json.key("reinitialisations").value(r.reinitialisations).key("band_rebuilds").value(r.band_rebuilds);
  json.key("mass_scaled_vertices").value(r.mass_scaled_vertices);
  json.key("solver_iterations").value(r.solver_iterations).key("solver_retries").value(r.solver_retries);
  json.key("time_step").value(r.time_step);
  json.key("gamma").value(r.gamma).key("mean_edge_length").value(r.mean_edge_length);
  json.key("curve_count").value(r.curve_count).key("curve_length").value(r.curve_length);
  json.key("junctions").value(static_cast<int>(result.curves.junctions.size()));
  json.key("energy_before").value(r.energy_before).key("energy_after").value(r.energy_after);
  json.key("events").begin_array();
  for (const auto& e : r.events) {
    json.begin_object().key("kind").value(e.kind).key("label").value(e.label).key("step").value(e.step);
    json.key("components_before").value(e.components_before).key("components_after").value(e.components_after);
    json.end_object();
  }
  json.end_array().end_object();
  out << "\n";
}

}  // namespace

int run_refine(int argc, char** argv) {
  const CommandSpec command = {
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
      {"--criterion", "C", 1, false, "concavity (default) | colour | constriction"},
      {"--colours", "FILE", 1, false, "for --criterion colour: one 'r g b' line (sRGB 0-1) per vertex"},
      {"--corner-colours", "", 0, false, "the --colours file has one line per face corner (3 per face)"},
      {"--colour-measure", "M", 1, false, "hue (default, the paper's) | lab"},
      {"--gamma", "G", 1, false, "scale of Eq. 5, default automatic"},
      {"--balloon", "NU", 1, false, "balloon force nu (Section 7.1), > 0 grows segments, default 0"},
      {"--band", "K", 1, false, "narrow band in rings, default 5"},
      {"--reinit", "K", 1, false, "reinitialise every K steps, default 40"},
      {"--max-steps", "N", 1, false,
       "step cap (a safety net), default automatic (" + std::to_string(kAutomaticExplicitSteps) + " explicit, " +
           std::to_string(kAutomaticSemiImplicitSteps) + " semi-implicit)"},
      {"--scheme", "S", 1, false, "explicit (default) | semi-implicit"},
      {"--time-step", "DT", 1, false, "time step, default automatic"},
      {"--single-level-set", "", 0, false, "the paper's single U (two-colourable segmentations only)"},
      {"--keep-segments", "", 0, false, "no segment vanishes (each keeps at least one vertex)"},
      {"--search-width", "W", 1, false,
       "tube half-width around each boundary, fraction of sqrt(smaller segment's area), default 0.3 (0 = none)"},
      {"--fidelity", "L", 1, false, "weight of the area moved, fraction of 1 / tube half-width, default automatic (weaker for constriction)"},
  }};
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
  RefineOptions options;
  const std::string criterion = args.value("--criterion", "concavity");
  if (criterion == "concavity") {
    options.criterion = Criterion::Concavity;
  } else if (criterion == "constriction") {
    options.criterion = Criterion::Constriction;
  } else if (criterion == "colour" || criterion == "color") {
    options.criterion = Criterion::Colour;
    if (!args.has("--colours")) throw std::invalid_argument("--criterion colour needs --colours FILE");
    const std::string measure = args.value("--colour-measure", "hue");
    if (measure != "hue" && measure != "lab") throw std::invalid_argument("--colour-measure: hue or lab");
    options.colour.measure = measure == "hue" ? ColourMeasure::Hue : ColourMeasure::Lab;
  } else {
    throw std::invalid_argument("--criterion: concavity, colour or constriction, got '" + criterion + "'");
  }
  if (args.has("--colours")) {
    if (options.criterion != Criterion::Colour) throw std::invalid_argument("--colours needs --criterion colour");
    const bool corners = args.has("--corner-colours");
    const Colours colours = read_colours(args.value("--colours"), corners ? 3 * F.rows() : V.rows(),
                                         corners ? "face corners" : "vertices");
    options.vertex_colours =
        corners ? corner_to_vertex_colours(F, V, colours, static_cast<int>(V.rows())) : colours;
  }
  options.concavity.gamma = options.colour.gamma = parse_double("--gamma", args.value("--gamma", "0"));
  options.flow.balloon = parse_double("--balloon", args.value("--balloon", "0"));
  options.flow.band_rings = parse_int("--band", args.value("--band", "5"));
  options.flow.reinit_interval = parse_int("--reinit", args.value("--reinit", "40"));
  options.flow.max_steps = parse_int("--max-steps", args.value("--max-steps", "-1"));
  options.flow.time_step = parse_double("--time-step", args.value("--time-step", "0"));
  const std::string scheme = args.value("--scheme", "explicit");
  if (scheme != "semi-implicit" && scheme != "explicit")
    throw std::invalid_argument("--scheme: semi-implicit or explicit, got '" + scheme + "'");
  options.flow.scheme = scheme == "explicit" ? Scheme::Explicit : Scheme::SemiImplicit;
  options.single_level_set = args.has("--single-level-set");
  options.flow.keep_segments = args.has("--keep-segments");
  options.search.width = parse_double("--search-width", args.value("--search-width", "0.3"));
  if (args.has("--fidelity")) options.search.fidelity = parse_double("--fidelity", args.value("--fidelity"));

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
  // What changed beyond the boundaries' shape, where a user reading the terminal sees it.
  for (const auto& e : r.events)
    std::cerr << "segrefine: segment " << e.label << " " << e.kind
              << (e.kind == "split" ? " into " + std::to_string(e.components_after) + " parts" : std::string()) << "\n";
  if (!r.converged)
    std::cerr << "segrefine: warning: stopped at the step cap (" << r.max_steps
              << " steps) before the boundaries settled; the result depends on where it stopped (raise --max-steps "
                 "or use --scheme semi-implicit)\n";
  return 0;
}

}  // namespace segrefine::cli
