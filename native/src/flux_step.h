// The parts of a step that the paper's scheme and the weak form's semi-implicit scheme share: the flux terms at the
// flux points, and the linearised semi-implicit solve with its substep retries. Data flow: phi -> gradient at the
// flux points -> Q = |grad phi| there -> divergence of g grad phi / Q, times |grad phi| at the updated vertices
// (Eq. 4, with the balloon of Section 7.1: phi_t = |grad phi| div(g grad phi / |grad phi|) - nu g |grad phi|).
#pragma once

#include <stdexcept>

#include "segrefine/flow_band.h"
#include "segrefine/krylov.h"

namespace segrefine {

// Per-step buffers, kept per band so that a step allocates nothing (Blender's jemalloc made per-step temporaries
// 8x slower).
struct FluxWork {
  Vector grad, face_q, point_weight, weight, norm, div, update, full, rhs, inverse_diagonal, scale;
  KrylovWorkspace solver;
};

// grad = flux phi at the flux points (x y z each), face_q = Q = sqrt(|grad|^2 + epsilon^2) and point_weight = g / Q
// there, as whole-array passes: one square root and one division per point, which stall the pipeline when taken
// one point at a time, vectorise this way.
void flux_terms(const SparseMatrix& flux, const Vector& phi, const Vector& flux_g, double epsilon, FluxWork& w);

// grad scaled by point_weight in place: the flux g grad phi / Q of an explicit step.
void weight_flux(FluxWork& w);

// One linearised step of length dt into w.update, after flux_terms and with w.norm = |grad phi| at the updated
// rows: (I - dt A(phi^n)) phi^{n+1} = phi^n over the updated rows, values beyond them held fixed. With
// inverse_lumped (the weak form) the rows scale to a symmetric positive definite system (conjugate gradients);
// without it (the paper's W_div W_grad) BiCGSTAB. False when the solve did not converge.
bool linearised_step(const FlowBand& band, const SparseMatrix& flux, const SparseMatrix& divergence, double dt,
                     const Vector* inverse_lumped, FluxWork& w, int& max_iterations);

// A semi-implicit step whose solve stalls even in 8 substeps: LevelSetFlow::step reports it as a divergence (the
// caller's time_step or the paper's W_div when one is in use, as for an explicit step).
struct SolveStalled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A semi-implicit step of length dt: advance(dt) solves one step into `update` (false when the solve stalled);
// a stalled step (stiff rows, e.g. near the mesh boundary) is retried as 2, 4, 8 substeps, counted in retries.
template <class Advance>
void semi_implicit_step(FlowBand& band, double dt, const Advance& advance, const Vector& update, int& retries) {
  if (advance(dt)) {
    band.phi.head(band.updated_rows) = update;
    return;
  }
  const Vector start = band.phi;
  for (int substeps = 2; substeps <= 8; substeps *= 2) {
    bool ok = true;
    for (int k = 0; k < substeps && ok; ++k) {
      ok = advance(dt / substeps);
      if (ok) band.phi.head(band.updated_rows) = update;
    }
    ++retries;
    const Vector result = update;  // rare path (a stalled solve): allocation does not matter
    band.phi = start;
    if (ok) {
      band.phi.head(band.updated_rows) = result;
      return;
    }
  }
  throw SolveStalled("the semi-implicit solve did not converge even in 8 substeps");
}

}  // namespace segrefine
