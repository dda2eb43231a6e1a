// segrefine cut MESH --labels IN.seg --out-mesh OUT.ply [--out-parts DIR] [refine options]
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "cli_common.h"
#include "commands.h"
#include "labelled_mesh_writer.h"
#include "refine_options.h"
#include "segrefine/cut.h"
#include "segrefine/mesh_io.h"
#include "segrefine/refine.h"

namespace segrefine::cli {
namespace {

std::string default_tolerance() {
  std::ostringstream text;
  text << CutOptions().snap_tolerance;
  return text.str();
}

}  // namespace

int run_cut(int argc, char** argv) {
  CommandSpec command = {
      "cut",
      "Refines the segmentation, then cuts the mesh along the refined curves (docs/cut.md): writes the cut mesh with "
      "a label per face and, with --out-parts, one mesh per segment.",
      {"MESH"},
      {
          {"--labels", "IN.seg", 1, true, "initial face labels (Princeton .seg; -1 = unlabelled)"},
          {"--out-mesh", "OUT.ply", 1, true, "the cut mesh: .ply (face property 'label'), .obj (groups) or .off"},
          {"--out-parts", "DIR", 1, false, "one mesh per segment, DIR/segment_<label> in --out-mesh's format"},
          {"--snap-tolerance", "T", 1, false,
           "snap curve points closer than T x the bounding box diagonal, default " + default_tolerance()},
      }};
  for (auto& spec : refine_option_specs()) command.options.push_back(spec);
  const ParsedArgs args = parse_args(argc, argv, command);
  if (args.help) return print_help(command);
  const std::string& mesh_path = args.positional[0];
  const std::string out_mesh = args.value("--out-mesh");
  check_labelled_mesh_path(out_mesh);
  const std::filesystem::path extension = std::filesystem::path(out_mesh).extension();
  const std::filesystem::path parts_dir = args.value("--out-parts");
  CutOptions cut_options;
  if (args.has("--snap-tolerance"))
    cut_options.snap_tolerance = parse_double("--snap-tolerance", args.value("--snap-tolerance"));
  Vertices V;
  Faces F;
  read_mesh(mesh_path, V, F);
  const IntVector labels = read_labels(args.value("--labels"), F.rows());
  const RefineOptions options = parse_refine_options(args, V, F);
  if (args.has("--out-parts")) {
    std::error_code error;
    std::filesystem::create_directories(parts_dir, error);
    if (error || !std::filesystem::is_directory(parts_dir))
      throw std::invalid_argument(parts_dir.string() + ": cannot create the directory");
  }

  CutResult cut;
  try {
    const RefineResult refined = refine(V, F, labels, options);
    cut = cut_mesh(V, F, refined.curves.curves, refined.vertex_labels, cut_options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(mesh_path + ": " + e.what());
  }
  write_labelled_mesh(out_mesh, cut.V, cut.F, cut.face_labels);
  const std::set<int> segments(cut.face_labels.data(), cut.face_labels.data() + cut.face_labels.size());
  if (args.has("--out-parts")) {
    for (int label : segments) {
      const MeshPart part = extract_part(cut.V, cut.F, cut.face_labels, label);
      const std::string path = (parts_dir / ("segment_" + segment_name(label) + extension.string())).string();
      write_labelled_mesh(path, part.V, part.F, IntVector::Constant(part.F.rows(), label));
    }
  }
  std::cout << "cut " << mesh_path << ": " << segments.size() << " segments, " << F.rows() << " -> " << cut.F.rows()
            << " faces, " << cut.curve_edges.rows() << " curve edges, " << cut.snapped_points
            << " curve points snapped\n";
  return 0;
}

}  // namespace segrefine::cli
