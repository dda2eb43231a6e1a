// cut_mesh as a pipeline of named stages (cut_internal.h), and the interpolation of input data onto its result.
#include "segrefine/cut.h"

#include <stdexcept>
#include <string>

#include "cut_internal.h"
#include "segrefine/mesh_topology.h"

namespace segrefine {

CutResult cut_mesh(const Vertices& V, const Faces& F, const std::vector<Curve>& curves, const IntVector& vertex_labels,
                   const CutOptions& options) {
  const MeshTopology t = build_topology(V, F);
  if (vertex_labels.size() != t.num_vertices)
    throw std::invalid_argument("cut: vertex_labels has " + std::to_string(vertex_labels.size()) + " entries for " +
                                std::to_string(t.num_vertices) + " vertices");
  if (!(options.snap_tolerance >= 0 && options.snap_tolerance < 0.01))
    throw std::invalid_argument("cut: snap_tolerance must lie in [0, 0.01)");
  // The snapping distance, on the scale of build_topology's zero-area floor (the bounding box's diagonal).
  const double snap_distance = options.snap_tolerance * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();

  cut_detail::CurveNetwork net = cut_detail::snap_curve_points(V, F, t, curves, snap_distance);
  net.pieces = cut_detail::curve_pieces(F, t, curves, net);
  net.degree = cut_detail::prune_loose_pieces(t, net.nodes, net.pieces);
  const cut_detail::KeptNodes kept = cut_detail::keep_nodes(t, net);
  CutResult result;
  result.snapped_points = net.snapped;
  cut_detail::write_vertices(V, F, t, net.nodes, kept, result);
  const cut_detail::CutFaces cut = cut_detail::cut_faces(V, F, t, net, kept);
  cut_detail::write_faces(cut, result);
  cut_detail::label_regions(t, net, kept, cut, vertex_labels, result);
  result.input_vertices = t.num_vertices;
  result.input_faces = t.num_faces;
  return result;
}

Eigen::MatrixXd interpolate_vertex_values(const CutResult& cut, const Eigen::MatrixXd& values) {
  if (values.rows() != cut.input_vertices)
    throw std::invalid_argument("interpolate_vertex_values: " + std::to_string(values.rows()) + " rows for " +
                                std::to_string(cut.input_vertices) + " input vertices");
  Eigen::MatrixXd out(cut.V.rows(), values.cols());
  for (Eigen::Index v = 0; v < cut.V.rows(); ++v) {
    out.row(v) = cut.origin_weights(v, 0) * values.row(cut.origin_vertices(v, 0));
    for (int k = 1; k < 3; ++k) out.row(v) += cut.origin_weights(v, k) * values.row(cut.origin_vertices(v, k));
  }
  return out;
}

Eigen::MatrixXd interpolate_corner_values(const CutResult& cut, const Eigen::MatrixXd& corner_values) {
  if (corner_values.rows() != 3 * static_cast<Eigen::Index>(cut.input_faces))
    throw std::invalid_argument("interpolate_corner_values: " + std::to_string(corner_values.rows()) +
                                " rows for 3 x " + std::to_string(cut.input_faces) + " input faces");
  Eigen::MatrixXd out(3 * cut.F.rows(), corner_values.cols());
  for (Eigen::Index row = 0; row < out.rows(); ++row) {
    const Eigen::Index parent = cut.face_parents[row / 3];
    out.row(row) = cut.corner_barycentric(row, 0) * corner_values.row(3 * parent);
    for (int k = 1; k < 3; ++k) out.row(row) += cut.corner_barycentric(row, k) * corner_values.row(3 * parent + k);
  }
  return out;
}

}  // namespace segrefine
