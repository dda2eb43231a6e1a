// How one time step evolves phi within a band. LevelSetFlow holds one scheme, chosen once (make_scheme): the
// explicit weak step (scheme_explicit_weak.cpp), the weak form's semi-implicit solve (scheme_semi_implicit.cpp), or
// the paper's W_grad and W_div, explicit or semi-implicit (scheme_paper.cpp). A scheme keeps its operators and work
// arrays per band slot (one slot per phase, rebuilt in place), so that a step allocates nothing.
#pragma once

#include <memory>
#include <vector>

#include "segrefine/flow_band.h"
#include "segrefine/level_set_flow.h"

namespace segrefine {

struct SchemeContext {
  const Vertices& V;
  const Faces& F;
  const DifferentialOperators& ops;
  const Vector& g;
  const FlowOptions& options;
  int num_bands;
};

class FlowScheme {
 public:
  virtual ~FlowScheme() = default;

  // ---- what the flow asks before it builds a band
  // Deepest ring a band needs for the band_rings given: the faces around the updated rows, or the support of W_grad.
  virtual int band_depth(int rings) const = 0;
  // The semi-implicit rule for the automatic time step (LevelSetFlow::automatic_time_step).
  virtual bool implicit() const = 0;
  // The automatic step lets the stiffest vertices have their lumped mass scaled (explicit weak).
  virtual bool scales_mass() const { return false; }
  // A row's step reads only old values, so rows can be left out of it: mirrored from a lower phase, or held
  // (FlowBand::evolved). The coupled solves step every row: a skipped row would be a lagged value in them.
  virtual bool steps_rows_apart() const { return false; }
  // Once the time step is known, before any band is built; row_bound: the #V Gershgorin bounds when the lumped
  // masses are scaled (scales_mass() and the automatic step), else null.
  virtual void start(double dt, const Vector* row_bound) = 0;

  // ---- per band slot b
  // The operators of a band just built; local_index maps a vertex to its index in band.vertices (-1 outside).
  virtual void build(int b, const FlowBand& band, const std::vector<int>& local_index) = 0;
  virtual void clear(int b) = 0;
  // band.evolved changed (only where steps_rows_apart()).
  virtual void rows_changed(int /*b*/, const FlowBand& /*band*/) {}
  // Eq. 4 (+ the area terms' normal speed, FlowBand::balloon_rate) over the band's updated rows, in band.phi.
  virtual void step(int b, FlowBand& band) = 0;
  // The flux (gradient at the flux points) and divergence operators of slot b as sparse matrices, for the
  // bare-product yardstick: the scheme's own, or assembled into the storage given.
  virtual void bare_operators(int b, const FlowBand& band, SparseMatrix& flux_storage, SparseMatrix& divergence_storage,
                              const SparseMatrix*& flux, const SparseMatrix*& divergence) const = 0;

  // ---- counters and messages
  virtual int mass_scaled_vertices() const { return 0; }
  virtual int solver_iterations() const { return 0; }
  virtual int solver_retries() const { return 0; }
  // Why this scheme can diverge at its automatic step (for LevelSetFlow::throw_diverged), or null.
  virtual const char* instability() const { return nullptr; }
};

std::unique_ptr<FlowScheme> make_explicit_weak_scheme(const SchemeContext& context);
std::unique_ptr<FlowScheme> make_semi_implicit_scheme(const SchemeContext& context);
std::unique_ptr<FlowScheme> make_paper_scheme(const SchemeContext& context);

}  // namespace segrefine
