// The explicit weak scheme: U^{n+1} = U^n + dt A(U^n) U^n with the P1 weak form (weak_form.h), computed on the faces
// directly (no matrices). It steps only the band's evolved rows, so two-phase interfaces are stepped once and held
// rows not at all, and it scales the lumped mass of vertices too stiff for the automatic step.
#include <algorithm>

#include "flow_scheme.h"
#include "weak_form.h"

namespace segrefine {
namespace {

// Explicit Euler is stable for dt * lambda <= 2; vertices whose Gershgorin bound gives dt * bound above this (10%
// margin) get their lumped mass scaled to bring it back.
constexpr double kMassScaling = 1.8;

class ExplicitWeakScheme : public FlowScheme {
 public:
  explicit ExplicitWeakScheme(const SchemeContext& context)
      : c_(context), data_(context.num_bands), face_index_(context.ops.topology.num_faces, -1) {}

  int band_depth(int rings) const override { return rings - 1; }
  bool implicit() const override { return false; }
  bool scales_mass() const override { return true; }
  bool steps_rows_apart() const override { return true; }

  void start(double dt, const Vector* row_bound) override {
    dt_ = dt;
    if (!row_bound) return;
    // Mass scaling changes how the stiffest vertices move on the way (not where the flow settles), so it only
    // comes with the automatic step; a caller's time_step gets the plain dynamics and must be stable itself.
    mass_scale_ = (dt * *row_bound / kMassScaling).cwiseMax(1.0);
    for (Eigen::Index v = 0; v < row_bound->size(); ++v) mass_scaled_ += dt * (*row_bound)(v) > kMassScaling;
  }

  void build(int b, const FlowBand& band, const std::vector<int>& local_index) override {
    build_weak_faces(c_.V, c_.F, c_.ops.topology, c_.g, band, local_index, face_index_,
                     mass_scale_.size() ? &mass_scale_ : nullptr, data_[b].faces);
  }
  void clear(int b) override { data_[b] = BandData(); }
  void rows_changed(int b, const FlowBand& band) override;
  void step(int b, FlowBand& band) override;
  void bare_operators(int b, const FlowBand& band, SparseMatrix& flux_storage, SparseMatrix& divergence_storage,
                      const SparseMatrix*& flux, const SparseMatrix*& divergence) const override {
    // The step keeps no matrices: the yardstick assembles them (outside its timing).
    assemble_weak_operators(c_.V, c_.F, band, data_[b].faces, flux_storage, divergence_storage);
    flux = &flux_storage;
    divergence = &divergence_storage;
  }
  int mass_scaled_vertices() const override { return mass_scaled_; }

 private:
  struct Work {
    Vector grad, face_q, point_weight, div, norm;
  };
  struct BandData {
    WeakFaces faces;
    Work work;
  };

  SchemeContext c_;
  std::vector<BandData> data_;
  std::vector<int> face_index_;  // #F scratch, all -1 between uses
  std::vector<char> evolved_, active_;
  std::vector<int> order_;
  Vector mass_scale_;  // #V lumped-mass factors (empty: no mass scaling)
  int mass_scaled_ = 0;
  double dt_ = 0;
};

// The faces around the evolved rows first, so that the step reads a prefix of the face arrays.
void ExplicitWeakScheme::rows_changed(int b, const FlowBand& band) {
  WeakFaces& f = data_[b].faces;
  evolved_.assign(band.vertices.size(), 0);
  for (int i : band.evolved) evolved_[i] = 1;
  const auto faces = static_cast<int>(f.corners.size());
  active_.resize(faces);
  f.active = 0;
  for (int k = 0; k < faces; ++k) {
    const auto& c = f.corners[k];
    active_[k] = evolved_[c[0]] || evolved_[c[1]] || evolved_[c[2]];
    f.active += active_[k];
  }
  // Usually the faces are in order already (the band and its neighbours' bands did not change).
  if (std::is_partitioned(active_.begin(), active_.end(), [](char a) { return a != 0; })) return;
  order_.clear();
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < faces; ++k)
      if ((active_[k] != 0) == (pass == 0)) order_.push_back(k);
  const auto ids = f.ids;
  const auto corners = f.corners;
  const auto stiffness = f.stiffness;
  const Vector area = f.area, g = f.g;
  for (int k = 0; k < faces; ++k) {
    f.ids[k] = ids[order_[k]];
    f.corners[k] = corners[order_[k]];
    std::copy_n(&stiffness[6 * order_[k]], 6, &f.stiffness[6 * k]);
    f.area(k) = area(order_[k]);
    f.g(k) = g(order_[k]);
  }
}

// Eq. 4 in place, over the faces. With K_f = A_f (grad B_i . grad B_j) the face's P1 stiffness, corner i's share of
// the weak divergence is w_f (K_f phi)_i and |grad phi_f|^2 = phi . K_f phi / A_f, so one pass gives K_f phi and
// |grad phi_f|^2, whole-array passes give Q_f and w_f = g_f / Q_f (a square root and a division per face vectorise
// that way), one pass scatters w_f K_f phi and the |grad phi| means to the corners, one updates the evolved rows.
void ExplicitWeakScheme::step(int b, FlowBand& band) {
  if (band.evolved.empty()) return;
  const WeakFaces& f = data_[b].faces;
  Work& w = data_[b].work;
  const int faces = f.active;
  const double* phi = band.phi.data();
  w.grad.resize(3 * faces);
  w.face_q.resize(faces);
  for (int k = 0; k < faces; ++k) {
    const auto& c = f.corners[k];
    const double* K = &f.stiffness[6 * k];
    const double p0 = phi[c[0]], p1 = phi[c[1]], p2 = phi[c[2]];
    const double s0 = K[0] * p0 + K[1] * p1 + K[2] * p2;
    const double s1 = K[1] * p0 + K[3] * p1 + K[4] * p2;
    const double s2 = K[2] * p0 + K[4] * p1 + K[5] * p2;
    w.grad(3 * k) = s0;
    w.grad(3 * k + 1) = s1;
    w.grad(3 * k + 2) = s2;
    w.face_q(k) = p0 * s0 + p1 * s1 + p2 * s2;
  }
  // phi . K_f phi cancels where phi is nearly constant on the face (K_f's rows sum to zero): its rounding error,
  // about 1e-16 (phi / h)^2, can make it slightly negative; in single precision it exceeded epsilon^2 (NaNs).
  const double epsilon = c_.options.epsilon;
  w.face_q = ((w.face_q.array() / f.area.head(faces).array()).max(0.0) + epsilon * epsilon).sqrt();
  w.point_weight = f.g.head(faces).cwiseQuotient(w.face_q);
  const auto size = static_cast<Eigen::Index>(band.vertices.size());
  w.div.setZero(size);
  w.norm.setZero(size);
  for (int k = 0; k < faces; ++k) {
    const auto& c = f.corners[k];
    const double weight = w.point_weight(k), q = f.area(k) / 3 * w.face_q(k);
    for (int j = 0; j < 3; ++j) {
      w.div(c[j]) += weight * w.grad(3 * k + j);
      w.norm(c[j]) += q;  // vertex_norms' mean, fused into this pass
    }
  }
  for (int i : band.evolved)
    // The mass scaling slows the area terms with the curvature term, so it changes no stationary state.
    band.phi(i) += dt_ * w.norm(i) * f.inverse_lumped(i) * f.inverse_mass(i) *
                   (-w.div(i) - band.balloon_rate(i) / f.inverse_lumped(i));
}

}  // namespace

std::unique_ptr<FlowScheme> make_explicit_weak_scheme(const SchemeContext& context) {
  return std::make_unique<ExplicitWeakScheme>(context);
}

}  // namespace segrefine
