// The semi-implicit weak scheme: (I - dt A(U^n)) U^{n+1} = U^n over the band's updated rows, A the P1 weak form
// (weak_form.h) as sparse matrices, solved by conjugate gradients (flux_step.h; numerical note 6). Stable at any
// step; the linearised scheme moves strongly curved fronts too slowly and merges fronts two edges apart at long
// steps, so the automatic step is semi_implicit_scale times the explicit bound.
#include "flow_scheme.h"
#include "flux_step.h"
#include "weak_form.h"

namespace segrefine {
namespace {

class SemiImplicitScheme : public FlowScheme {
 public:
  explicit SemiImplicitScheme(const SchemeContext& context)
      : c_(context), data_(context.num_bands), face_index_(context.ops.topology.num_faces, -1) {}

  int band_depth(int rings) const override { return rings - 1; }
  bool implicit() const override { return true; }
  void start(double dt, const Vector*) override { dt_ = dt; }

  void build(int b, const FlowBand& band, const std::vector<int>& local_index) override {
    BandData& d = data_[b];
    build_weak_faces(c_.V, c_.F, c_.ops.topology, c_.g, band, local_index, face_index_, nullptr, d.faces);
    assemble_weak_operators(c_.V, c_.F, band, d.faces, d.flux, d.divergence);
  }
  void clear(int b) override { data_[b] = BandData(); }

  void step(int b, FlowBand& band) override {
    BandData& d = data_[b];
    FluxWork& w = d.work;
    auto advance = [&](double dt) {
      flux_terms(d.flux, band.phi, d.faces.g, c_.options.epsilon, w);
      vertex_norms(band, d.faces, w.face_q, w.div, w.norm);
      return linearised_step(band, d.flux, d.divergence, dt, &d.faces.inverse_lumped, w, iterations_);
    };
    semi_implicit_step(band, dt_, advance, w.update, retries_);
  }

  void bare_operators(int b, const FlowBand&, SparseMatrix&, SparseMatrix&, const SparseMatrix*& flux,
                      const SparseMatrix*& divergence) const override {
    flux = &data_[b].flux;
    divergence = &data_[b].divergence;
  }
  int solver_iterations() const override { return iterations_; }
  int solver_retries() const override { return retries_; }

 private:
  struct BandData {
    WeakFaces faces;
    SparseMatrix flux, divergence;  // the face gradients and -M^-1 P^T diag(area)
    FluxWork work;
  };

  SchemeContext c_;
  std::vector<BandData> data_;
  std::vector<int> face_index_;  // #F scratch, all -1 between uses
  double dt_ = 0;
  int iterations_ = 0, retries_ = 0;
};

}  // namespace

std::unique_ptr<FlowScheme> make_semi_implicit_scheme(const SchemeContext& context) {
  return std::make_unique<SemiImplicitScheme>(context);
}

}  // namespace segrefine
