// The paper's discretisation (Eq. 4 with W_grad of Section 5 and W_div of Eq. 10), explicit (the paper's scheme)
// or semi-implicit (BiCGSTAB: W_div W_grad is not symmetric). Its composition has growing modes on irregular
// meshes (docs/design.md); it is kept to reproduce the paper. The band reaches two rings beyond W_grad's rows so
// that every fit's support (at most the 2-ring) lies inside it and the band's operators are exact sub-matrices of
// the global ones.
#include <algorithm>
#include <stdexcept>

#include "flow_scheme.h"
#include "flux_step.h"

namespace segrefine {
namespace {

class PaperScheme : public FlowScheme {
 public:
  explicit PaperScheme(const SchemeContext& context) : c_(context), data_(context.num_bands) {}

  int band_depth(int rings) const override { return rings + 2; }
  bool implicit() const override { return c_.options.scheme == Scheme::SemiImplicit; }
  void start(double dt, const Vector*) override { dt_ = dt; }
  void build(int b, const FlowBand& band, const std::vector<int>& local_index) override;
  void clear(int b) override { data_[b] = BandData(); }
  void step(int b, FlowBand& band) override;
  void bare_operators(int b, const FlowBand&, SparseMatrix&, SparseMatrix&, const SparseMatrix*& flux,
                      const SparseMatrix*& divergence) const override {
    flux = &data_[b].G;
    divergence = &data_[b].divergence;
  }
  int solver_iterations() const override { return iterations_; }
  int solver_retries() const override { return retries_; }
  const char* instability() const override {
    return "the paper's W_div is unstable on this mesh (divergence 'weak' is not)";
  }

 private:
  // G = the paper's W_grad rows (|grad phi| at the updated rows and the flux points), divergence = W_div of Eq. 10,
  // flux_g = g at the flux points, all in local indices; vertices[0, gradient_rows) are within band_rings.
  struct BandData {
    int gradient_rows = 0;
    SparseMatrix G, divergence;
    Vector flux_g;
    FluxWork work;
  };

  SchemeContext c_;
  std::vector<BandData> data_;
  double dt_ = 0;
  int iterations_ = 0, retries_ = 0;
};

void PaperScheme::build(int b, const FlowBand& band, const std::vector<int>& local_index) {
  BandData& d = data_[b];
  const int rings = c_.options.band_rings;
  d.gradient_rows =
      static_cast<int>(std::upper_bound(band.depth.begin(), band.depth.end(), rings) - band.depth.begin());
  // The paper's W_grad rows give |grad phi| at the updated vertices and the gradient at the flux points.
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < d.gradient_rows; ++i)
    for (int c = 0; c < 3; ++c)
      for (SparseMatrix::InnerIterator it(c_.ops.gradient, 3 * band.vertices[i] + c); it; ++it) {
        const int j = local_index[it.col()];
        if (j < 0) throw std::logic_error("fit support reaches outside the narrow band");
        triplets.emplace_back(3 * i + c, j, it.value());
      }
  d.G.resize(3 * d.gradient_rows, static_cast<Eigen::Index>(band.vertices.size()));
  d.G.setFromTriplets(triplets.begin(), triplets.end());
  triplets.clear();
  // Flux g grad phi / |grad phi| at the gradient rows, then W_div (Eq. 10) at the updated rows.
  for (int i = 0; i < band.updated_rows; ++i)
    for (SparseMatrix::InnerIterator it(c_.ops.divergence, band.vertices[i]); it; ++it) {
      const int j = local_index[it.col() / 3];
      if (j < 0 || j >= d.gradient_rows) throw std::logic_error("fit support reaches outside the narrow band");
      triplets.emplace_back(i, 3 * j + it.col() % 3, it.value());
    }
  d.divergence.resize(band.updated_rows, 3 * d.gradient_rows);
  d.divergence.setFromTriplets(triplets.begin(), triplets.end());
  d.flux_g.resize(d.gradient_rows);
  for (int i = 0; i < d.gradient_rows; ++i) d.flux_g(i) = c_.g(band.vertices[i]);
}

void PaperScheme::step(int b, FlowBand& band) {
  BandData& d = data_[b];
  FluxWork& w = d.work;
  const int updated = band.updated_rows;
  auto flux_and_norm = [&] {
    flux_terms(d.G, band.phi, d.flux_g, c_.options.epsilon, w);
    w.norm = w.face_q.head(updated);  // |grad phi| from W_grad at the updated rows
  };
  if (!implicit()) {
    flux_and_norm();
    weight_flux(w);
    // In place: row i reads only its own old value.
    w.div.noalias() = d.divergence * w.grad;
    for (int i = 0; i < updated; ++i) band.phi(i) += dt_ * w.norm(i) * (w.div(i) - band.balloon_rate(i));
    return;
  }
  auto advance = [&](double dt) {
    flux_and_norm();
    return linearised_step(band, d.G, d.divergence, dt, nullptr, w, iterations_);
  };
  semi_implicit_step(band, dt_, advance, w.update, retries_);
}

}  // namespace

std::unique_ptr<FlowScheme> make_paper_scheme(const SchemeContext& context) {
  return std::make_unique<PaperScheme>(context);
}

}  // namespace segrefine
