// CGAL is confined to this file and mesh_io.cpp: its headers cost 30-60 s per translation unit.
#include "segrefine/sdf_segmentation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace segrefine {

IntVector segment_sdf(const Vertices& V, const Faces& F, int clusters, double smoothing_lambda) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  using face_descriptor = Mesh::Face_index;

  if (clusters < 1) throw std::invalid_argument("clusters must be at least 1, got " + std::to_string(clusters));
  if (!(smoothing_lambda >= 0 && smoothing_lambda <= 1))
    throw std::invalid_argument("smoothing must lie in [0, 1], got " + std::to_string(smoothing_lambda));
  if (F.rows() == 0) throw std::invalid_argument("mesh has no faces");

  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) vertices.push_back(mesh.add_vertex({V(i, 0), V(i, 1), V(i, 2)}));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw std::invalid_argument("face " + std::to_string(f) + " refers to vertex " + std::to_string(F(f, k)) +
                                    " (the mesh has " + std::to_string(V.rows()) + ")");
    // Surface_mesh numbers faces in insertion order, so face f stays face f.
    if (mesh.add_face(vertices[F(f, 0)], vertices[F(f, 1)], vertices[F(f, 2)]) == Mesh::null_face())
      throw std::invalid_argument("face " + std::to_string(f) +
                                  " cannot join the mesh (repeated vertex, non-manifold edge or flipped orientation)");
  }

  auto sdf = mesh.add_property_map<face_descriptor, double>("f:sdf", 0.0).first;
  auto segment = mesh.add_property_map<face_descriptor, std::size_t>("f:segment", 0).first;
  CGAL::sdf_values(mesh, sdf);
  CGAL::segmentation_from_sdf_values(mesh, sdf, segment, static_cast<std::size_t>(clusters), smoothing_lambda);

  IntVector labels(F.rows());
  for (face_descriptor f : mesh.faces()) labels(static_cast<Eigen::Index>(f.idx())) = static_cast<int>(segment[f]);
  return labels;
}

}  // namespace segrefine
