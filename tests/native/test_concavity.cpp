#include <gtest/gtest.h>

#include "flow_meshes.h"
#include "segrefine/concavity.h"

using namespace segrefine;

namespace {

// Cylinder r = 1 below z = 0, annulus at z = 0, cylinder r = 0.5 above: concave crease at (r = 0.5, z = 0).
// `length` extends the upper cylinder; rings keep their spacing, so the crease is sampled the same way.
test_meshes::Mesh stepped_tube(double length = 2.5) {
  return flow_meshes::revolution(80, static_cast<int>(std::lround(40 * length)), [length](double s) {
    const double a = length * s;
    if (a < 1) return Eigen::Vector2d(1.0, a - 1);
    if (a < 1.5) return Eigen::Vector2d(1.0 - (a - 1), 0.0);
    return Eigen::Vector2d(0.5, a - 1.5);
  });
}

}  // namespace

TEST(Concavity, SphereIsConvexWhateverTheWinding) {
  auto m = test_meshes::icosphere(3);
  for (int flip = 0; flip < 2; ++flip) {
    if (flip) m.F.col(1).swap(m.F.col(2));  // inward winding: the outward fix must undo it
    const auto ops = build_operators(m.V, m.F);
    const Vector K = min_curvature(m.V, m.F, ops, 0);
    EXPECT_GT(K.minCoeff(), 0.9);  // 1 / R = 1, fitted (tolerance 10%)
    EXPECT_LT(K.maxCoeff(), 1.1);
    const Vector g = concavity_indicator(m.V, m.F, ops, {});
    EXPECT_EQ(g.minCoeff(), 1.0);  // convex regions never attract
  }
}

TEST(Concavity, CreaseBetweenCylindersIsConcave) {
  const auto m = stepped_tube();
  const auto ops = build_operators(m.V, m.F);
  const Vector K = min_curvature(m.V, m.F, ops);
  const Vector g = concavity_indicator(m.V, m.F, ops, {});
  double g_crease = 1, g_far = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const double r = m.V.row(v).head<2>().norm(), z = m.V(v, 2);
    if (std::abs(r - 0.5) < 1e-9 && std::abs(z) < 1e-9) {
      EXPECT_LT(K(v), 0) << "crease vertex " << v;
      g_crease = std::min(g_crease, g(v));
    }
    if (z > 0.5) g_far = std::max(g_far, 1 - g(v));
  }
  // The crease ring and its smoothed flanks are the tube's only concave part: half of that concavity lies below the
  // automatic gamma, so the crease itself, where |K| is largest, has g below 1/2 (lower with a smaller gamma).
  EXPECT_LT(g_crease, 0.5);
  EXPECT_NEAR(g_crease, g.minCoeff(), 1e-12);
  ConcavityOptions sharper;
  sharper.gamma = 0.5 * -K.minCoeff();
  EXPECT_NEAR(concavity_indicator(m.V, m.F, ops, sharper).minCoeff(), 0.2, 1e-9);
  EXPECT_LT(g_far, 1e-6) << "cylinder walls are not concave";
}

TEST(Concavity, ScaleFreeAutomaticGamma) {
  auto m = stepped_tube();
  const auto ops = build_operators(m.V, m.F);
  const Vector g = concavity_indicator(m.V, m.F, ops, {});
  m.V *= 37.0;
  const auto scaled_ops = build_operators(m.V, m.F);
  const Vector g_scaled = concavity_indicator(m.V, m.F, scaled_ops, {});
  EXPECT_LT((g - g_scaled).cwiseAbs().maxCoeff(), 1e-9);
}

// A cylinder's k_min is zero up to rounding (1e-15), or up to the noise of coordinates a modeller stored in single
// precision (1e-7 of the size), so about half its vertices come out concave.
// They must weigh nothing, or the automatic gamma would depend on how much flat or cylindrical surface the mesh
// has (and so on its resolution: a crease's curvature grows as 1/h while the noise stays).
TEST(Concavity, AutomaticGammaIgnoresTheFlatPartsAroundACrease) {
  double gamma_short = 0, gamma_long = 0, gamma_noisy = 0;
  for (double length : {2.5, 10.0}) {
    const auto m = stepped_tube(length);
    const auto ops = build_operators(m.V, m.F);
    concavity_indicator(m.V, m.F, ops, {}, length == 2.5 ? &gamma_short : &gamma_long);
  }
  auto noisy = stepped_tube(10.0);
  for (Eigen::Index v = 0; v < noisy.V.rows(); ++v)  // a deterministic 1e-7 jitter, as float32 storage leaves
    for (int c = 0; c < 3; ++c) noisy.V(v, c) += 1e-7 * std::sin(12.9898 * v + 78.233 * c);
  concavity_indicator(noisy.V, noisy.F, build_operators(noisy.V, noisy.F), {}, &gamma_noisy);
  EXPECT_NEAR(gamma_long, gamma_short, 1e-6 * gamma_short);
  EXPECT_NEAR(gamma_noisy, gamma_short, 1e-3 * gamma_short);
}

TEST(Concavity, NonOrientableMeshIsAClearError) {
  const auto moebius = test_meshes::parametric(40, 4, true, true, false, [](double s, double t) {
    const double a = 2 * M_PI * s, w = 0.3 * (t - 0.5);
    return Vec3((1 + w * std::cos(a / 2)) * std::cos(a), (1 + w * std::cos(a / 2)) * std::sin(a), w * std::sin(a / 2));
  });
  const auto ops = build_operators(moebius.V, moebius.F);
  try {
    concavity_indicator(moebius.V, moebius.F, ops, {});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non-orientable"), std::string::npos) << e.what();
  }
}
