// extract_part (cut.h): one segment of the cut mesh as a manifold mesh of its own, a pinched vertex once per fan.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <tuple>

#include "cut_internal.h"

namespace segrefine {

MeshPart extract_part(const Vertices& V, const Faces& F, const IntVector& face_labels, int label) {
  if (face_labels.size() != F.rows())
    throw std::invalid_argument("extract_part: face_labels has " + std::to_string(face_labels.size()) +
                                " entries for " + std::to_string(F.rows()) + " faces");
  std::vector<int> faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (face_labels[f] == label) faces.push_back(static_cast<int>(f));
  const int m = static_cast<int>(faces.size());
  // Corners 3 i + k of the part's faces; corners at one vertex join across every edge two part faces share, so a
  // vertex's corners fall into one class per fan of the part around it.
  auto corner_at = [&](int i, int v) {
    for (int k = 0; k < 3; ++k)
      if (F(faces[i], k) == v) return 3 * i + k;
    return -1;
  };
  std::vector<std::tuple<int, int, int>> edges;  // (smaller vertex, larger vertex, face i)
  edges.reserve(3 * m);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < 3; ++k) {
      const int u = F(faces[i], k), w = F(faces[i], (k + 1) % 3);
      edges.emplace_back(std::min(u, w), std::max(u, w), i);
    }
  std::sort(edges.begin(), edges.end());
  cut_detail::UnionFind fans(3 * m);
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    const auto [u, w, i] = edges[k];
    const auto [u2, w2, j] = edges[k + 1];
    if (u != u2 || w != w2) continue;
    fans.unite(corner_at(i, u), corner_at(j, u));
    fans.unite(corner_at(i, w), corner_at(j, w));
  }
  MeshPart part;
  std::vector<int> class_vertex(3 * m, -1), vertices;
  part.F.resize(m, 3);
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < 3; ++k) {
      int& id = class_vertex[fans.find(3 * i + k)];
      if (id < 0) id = static_cast<int>(vertices.size()), vertices.push_back(F(faces[i], k));
      part.F(i, k) = id;
    }
  part.vertices = Eigen::Map<const IntVector>(vertices.data(), static_cast<Eigen::Index>(vertices.size()));
  part.faces = Eigen::Map<const IntVector>(faces.data(), m);
  part.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) part.V.row(v) = V.row(vertices[v]);
  return part;
}

}  // namespace segrefine
