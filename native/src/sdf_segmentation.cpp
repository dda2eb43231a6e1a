// CGAL is confined to this file and mesh_io.cpp: its headers cost 30-60 s per translation unit.
#include "segrefine/sdf_segmentation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace segrefine {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

void check_geometry(const Vertices& V, const Faces& F) {
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite())
      throw std::invalid_argument("vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw std::invalid_argument("face " + std::to_string(f) + " refers to vertex " + std::to_string(F(f, k)) +
                                    " (the mesh has " + std::to_string(V.rows()) + ")");
    const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    if (!((b - a).cross(c - a).norm() > 0))
      throw std::invalid_argument("face " + std::to_string(f) +
                                  " has zero area (the shape diameter function casts "
                                  "rays along face normals)");
  }
}

// The first border halfedge, named by its input vertices and face, or nothing when the mesh is closed.
void require_closed(const Mesh& mesh) {
  for (Mesh::Halfedge_index h : mesh.halfedges()) {
    if (!mesh.is_border(h)) continue;
    const Mesh::Halfedge_index inside = mesh.opposite(h);
    throw std::invalid_argument(
        "the mesh is open: edge (" + std::to_string(mesh.source(inside).idx()) + ", " +
        std::to_string(mesh.target(inside).idx()) + ") of face " + std::to_string(mesh.face(inside).idx()) +
        " has no face on its other side (the shape diameter function needs a closed mesh: fill its holes first)");
  }
}

// The values CGAL's k-means clusters: the SDF values as segmentation_from_sdf_values log-normalises them
// (Surface_mesh_segmentation::log_normalize_sdf_values, alpha 5), counted once each.
int distinct_clustered_values(const Mesh& mesh, const Mesh::Property_map<Mesh::Face_index, double>& sdf) {
  const double alpha = 5.0;
  std::vector<double> values;
  values.reserve(mesh.number_of_faces());
  for (Mesh::Face_index f : mesh.faces()) {
    if (!std::isfinite(sdf[f]))
      throw std::invalid_argument("the shape diameter function is undefined at face " + std::to_string(f.idx()));
    values.push_back(std::log(sdf[f] * alpha + 1) / std::log(alpha + 1));
  }
  std::sort(values.begin(), values.end());
  return static_cast<int>(std::unique(values.begin(), values.end()) - values.begin());
}

}  // namespace

IntVector segment_sdf(const Vertices& V, const Faces& F, int clusters, double smoothing_lambda, int* clusters_used) {
  using face_descriptor = Mesh::Face_index;

  if (clusters < 1 || clusters > kMaxSdfClusters)
    throw std::invalid_argument("clusters must lie in [1, " + std::to_string(kMaxSdfClusters) + "], got " +
                                std::to_string(clusters));
  if (!(smoothing_lambda >= 0 && smoothing_lambda <= 1))
    throw std::invalid_argument("smoothing must lie in [0, 1], got " + std::to_string(smoothing_lambda));
  if (F.rows() == 0) throw std::invalid_argument("mesh has no faces");
  check_geometry(V, F);

  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) vertices.push_back(mesh.add_vertex({V(i, 0), V(i, 1), V(i, 2)}));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    // Surface_mesh numbers faces in insertion order, so face f stays face f.
    if (mesh.add_face(vertices[F(f, 0)], vertices[F(f, 1)], vertices[F(f, 2)]) == Mesh::null_face())
      throw std::invalid_argument("face " + std::to_string(f) +
                                  " cannot join the mesh (repeated vertex, non-manifold edge or flipped orientation)");
  }
  require_closed(mesh);

  auto sdf = mesh.add_property_map<face_descriptor, double>("f:sdf", 0.0).first;
  auto segment = mesh.add_property_map<face_descriptor, std::size_t>("f:segment", 0).first;
  CGAL::sdf_values(mesh, sdf);
  const int used = std::min(clusters, distinct_clustered_values(mesh, sdf));
  if (clusters_used) *clusters_used = used;
  CGAL::segmentation_from_sdf_values(mesh, sdf, segment, static_cast<std::size_t>(used), smoothing_lambda);

  IntVector labels(F.rows());
  for (face_descriptor f : mesh.faces()) labels(static_cast<Eigen::Index>(f.idx())) = static_cast<int>(segment[f]);
  return labels;
}

}  // namespace segrefine
