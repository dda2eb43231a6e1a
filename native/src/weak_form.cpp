#include "weak_form.h"

#include <Eigen/Geometry>
#include <stdexcept>

namespace segrefine {

double hat_gradients(const Vertices& V, const Faces& F, int f, Vec3 basis[3]) {
  const Vec3 p[3] = {V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))};
  const Vec3 normal = (p[1] - p[0]).cross(p[2] - p[0]);
  const double area = 0.5 * normal.norm();
  const Vec3 unit = normal / (2 * area);
  for (int c = 0; c < 3; ++c) basis[c] = unit.cross(p[(c + 2) % 3] - p[(c + 1) % 3]) / (2 * area);
  return area;
}

void build_weak_faces(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& g, const FlowBand& band,
                      const std::vector<int>& local_index, std::vector<int>& face_index, const Vector* mass_scale,
                      WeakFaces& faces) {
  std::vector<int> ids;
  for (int i = 0; i < band.updated_rows; ++i)
    for (int f : t.vertex_faces[band.vertices[i]])
      if (face_index[f] < 0) {
        face_index[f] = static_cast<int>(ids.size());
        ids.push_back(f);
      }
  const auto points = static_cast<Eigen::Index>(ids.size());
  faces.ids = ids;
  faces.corners.resize(ids.size());
  faces.stiffness.resize(6 * ids.size());
  faces.area.resize(points);
  faces.g.resize(points);
  for (Eigen::Index k = 0; k < points; ++k) {
    const int f = ids[k];
    Vec3 basis[3];
    faces.area(k) = hat_gradients(V, F, f, basis);
    double* stiffness = &faces.stiffness[6 * k];
    for (int a = 0, n = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) stiffness[n++] = faces.area(k) * basis[a].dot(basis[b]);
    faces.g(k) = 0;
    for (int c = 0; c < 3; ++c) {
      faces.g(k) += g(F(f, c)) / 3;
      faces.corners[k][c] = local_index[F(f, c)];
      if (faces.corners[k][c] < 0) throw std::logic_error("a face of the narrow band reaches outside it");
    }
  }
  faces.inverse_lumped.resize(band.updated_rows);
  faces.inverse_mass.resize(band.updated_rows);
  for (int i = 0; i < band.updated_rows; ++i) {
    const int v = band.vertices[i];
    double lumped = 0;
    for (int f : t.vertex_faces[v]) lumped += faces.area(face_index[f]) / 3;
    faces.inverse_lumped(i) = 1 / lumped;
    // Selective mass scaling: a vertex too stiff for the explicit step gets a larger lumped mass.
    faces.inverse_mass(i) = mass_scale ? 1 / (lumped * (*mass_scale)(v)) : 1 / lumped;
  }
  for (int f : ids) face_index[f] = -1;
  faces.active = static_cast<int>(points);
}

void vertex_norms(const FlowBand& band, const WeakFaces& faces, const Vector& face_q, Vector& accumulator,
                  Vector& norm) {
  accumulator.setZero(static_cast<Eigen::Index>(band.vertices.size()));
  for (int k = 0; k < faces.active; ++k)
    for (int j : faces.corners[k]) accumulator(j) += faces.area(k) / 3 * face_q(k);
  norm = accumulator.head(band.updated_rows).cwiseProduct(faces.inverse_lumped);
}

void assemble_weak_operators(const Vertices& V, const Faces& F, const FlowBand& band, const WeakFaces& faces,
                             SparseMatrix& flux, SparseMatrix& divergence) {
  std::vector<Eigen::Triplet<double>> flux_entries, divergence_entries;
  std::vector<int> row_of(band.vertices.size(), -1);
  for (size_t r = 0; r < band.evolved.size(); ++r) row_of[band.evolved[r]] = static_cast<int>(r);
  for (int k = 0; k < faces.active; ++k) {
    Vec3 basis[3];
    hat_gradients(V, F, faces.ids[k], basis);
    for (int c = 0; c < 3; ++c) {
      const int j = faces.corners[k][c];
      for (int x = 0; x < 3; ++x) {
        const double value = basis[c](x);
        flux_entries.emplace_back(3 * k + x, j, value);
        if (row_of[j] >= 0)
          divergence_entries.emplace_back(row_of[j], 3 * k + x, -faces.area(k) * value * faces.inverse_mass(j));
      }
    }
  }
  flux.resize(3 * faces.active, static_cast<Eigen::Index>(band.vertices.size()));
  flux.setFromTriplets(flux_entries.begin(), flux_entries.end());
  divergence.resize(static_cast<Eigen::Index>(band.evolved.size()), 3 * faces.active);
  divergence.setFromTriplets(divergence_entries.begin(), divergence_entries.end());
}

}  // namespace segrefine
