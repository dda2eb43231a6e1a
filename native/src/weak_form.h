// The P1 finite-element weak form of div(g grad phi / |grad phi|) over a band, shared by the explicit weak step and
// the semi-implicit solve: (L phi)_i = -1/M_i sum_f A_f w_f grad B_i . grad phi_f over the faces around i, with
// lumped areas M_i. L = -M^-1 P^T diag(A w) P is negative semi-definite in the M inner product for any weights
// w >= 0, so the flow cannot grow modes, and mesh boundaries get the natural condition.
#pragma once

#include <array>
#include <vector>

#include "segrefine/flow_band.h"
#include "segrefine/mesh_topology.h"

namespace segrefine {

// Gradients of the three hat functions of face f (constant on it), and its area.
double hat_gradients(const Vertices& V, const Faces& F, int f, Vec3 basis[3]);

// The faces around a band's updated rows (its flux points): mesh face, corners (local indices), P1 stiffness
// A_f grad B_i . grad B_j (6 per face: 00 01 02 11 12 22), area and mean g; the first `active` are the faces the
// step reads (around evolved rows), in that order.
struct WeakFaces {
  std::vector<int> ids;
  std::vector<std::array<int, 3>> corners;
  std::vector<double> stiffness;
  Vector area, g;
  Vector inverse_lumped, inverse_mass;  // per updated row: 1 / lumped area, 1 / (mass-scaled) lumped area
  int active = 0;
};

// The faces of `band` (built with local_index, vertex -> local index); face_index is #F scratch, all -1, left so.
// mass_scale: #V factors of the lumped masses (selective mass scaling), or null.
void build_weak_faces(const Vertices& V, const Faces& F, const MeshTopology& t, const Vector& g, const FlowBand& band,
                      const std::vector<int>& local_index, std::vector<int>& face_index, const Vector* mass_scale,
                      WeakFaces& faces);

// |grad phi| at each updated row i: the area-weighted mean of the face gradients' Q around it (first order, like
// the P1 flux). A harmonic mean (the lumped mass of Walkington's scheme) is smaller wherever a face straddles a
// ridge of phi and delays pinch-offs (a thin bar then splits too late).
void vertex_norms(const FlowBand& band, const WeakFaces& faces, const Vector& face_q, Vector& accumulator,
                  Vector& norm);

// The weak form's operators over the band's evolved rows and active faces, as sparse matrices: flux = the P1
// face gradients (3 rows per face, x y z), divergence = -M^-1 P^T diag(area) (one row per evolved row).
void assemble_weak_operators(const Vertices& V, const Faces& F, const FlowBand& band, const WeakFaces& faces,
                             SparseMatrix& flux, SparseMatrix& divergence);

}  // namespace segrefine
