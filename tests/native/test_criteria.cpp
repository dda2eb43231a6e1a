// Criteria beyond concavity: colour boundaries (Section 7.1), constrictions (Section 7.2), regions.
#include <gtest/gtest.h>

#include <random>

#include "flow_meshes.h"
#include "segrefine/refine.h"

using namespace segrefine;
using flow_meshes::label_faces;

namespace {

double mean_distance(const ZeroLevelSet& z, const std::function<double(const Vec3&)>& distance) {
  double sum = 0;
  int count = 0;
  for (const auto& c : z.curves)
    for (const auto& p : c.points) {
      sum += std::abs(distance(p.xyz));
      ++count;
    }
  return count ? sum / count : INFINITY;
}

double mean_edge(const test_meshes::Mesh& m) {
  double sum = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  return sum / (3.0 * m.F.rows());
}

// Latitude of the wavy colour boundary on the unit sphere at longitude a.
double wave(double a) { return 0.15 * std::sin(3 * a); }

Colours paint(const test_meshes::Mesh& m, const std::function<bool(const Vec3&)>& first, const Vec3& a, const Vec3& b) {
  Colours c(m.V.rows(), 3);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) c.row(v) = first(m.V.row(v)) ? a : b;
  return c;
}

}  // namespace

// A sphere in two colours with a wavy boundary; a small cap far from it, grown by the balloon, stops on it.
TEST(Criteria, ColourBoundaryOnSphereBothMeasures) {
  const auto m = test_meshes::icosphere(5);
  const double h = mean_edge(m);
  const Colours colours = paint(
      m, [](const Vec3& p) { return p.z() > wave(std::atan2(p.y(), p.x())); }, Vec3(0.85, 0.2, 0.15),
      Vec3(0.15, 0.35, 0.85));
  const IntVector region = label_faces(m, [](const Vec3& c) { return c.z() > 0.85 * c.norm() ? 0 : -1; });
  for (ColourMeasure measure : {ColourMeasure::Hue, ColourMeasure::Lab}) {
    RefineOptions options;
    options.criterion = Criterion::Colour;
    options.vertex_colours = colours;
    options.colour.measure = measure;
    options.flow.balloon = 5.0;  // the front moves at nu g against the unlabelled phase: beats the cap's curvature
    options.flow.max_steps = 4000;
    const RefineResult r = refine(m.V, m.F, region, options);
    // Distance along the sphere to the boundary, approximated by the latitude difference (small near it).
    const double d = mean_distance(r.curves, [](const Vec3& p) {
      return std::asin(std::clamp(p.z(), -1.0, 1.0)) - std::asin(wave(std::atan2(p.y(), p.x())));
    });
    EXPECT_LT(d, 0.5 * h) << (measure == ColourMeasure::Hue ? "hue" : "lab") << ": " << d / h << " edges";
    EXPECT_EQ(r.curves.curves.size(), 1u);
  }
}

// Three grey blobs on a coloured sphere, one initial curve around all of them, shrunk by the balloon: it ends as
// three curves, one around each blob (the paper's Fig. 7).
TEST(Criteria, OneCurveFindsSeveralColourBlobs) {
  const auto m = test_meshes::icosphere(5);
  const double h = mean_edge(m);
  const std::vector<Vec3> centres = {Vec3(1, 0, 0.3).normalized(), Vec3(-0.5, 0.85, 0.3).normalized(),
                                     Vec3(-0.5, -0.85, 0.3).normalized()};
  const double radius = 0.35;  // chord
  auto blob = [&](const Vec3& p) {
    for (const auto& c : centres)
      if ((p.normalized() - c).norm() < radius) return true;
    return false;
  };
  const Colours colours = paint(m, blob, Vec3(0.5, 0.5, 0.5), Vec3(0.9, 0.6, 0.1));
  const IntVector region = label_faces(m, [](const Vec3& c) { return c.z() > -0.4 * c.norm() ? 0 : -1; });
  RefineOptions options;
  options.criterion = Criterion::Colour;
  options.vertex_colours = colours;
  options.flow.balloon = -5.0;
  options.flow.max_steps = 3000;
  const RefineResult r = refine(m.V, m.F, region, options);
  ASSERT_EQ(r.curves.curves.size(), 3u);
  const double d = mean_distance(r.curves, [&](const Vec3& p) {
    double best = INFINITY;
    for (const auto& c : centres) best = std::min(best, std::abs((p.normalized() - c).norm() - radius));
    return best;
  });
  EXPECT_LT(d, 0.5 * h) << d / h << " edges";
  bool split = false;
  for (const auto& e : r.report.events) split |= e.kind == "split" && e.label == 0;
  EXPECT_TRUE(split);
}

// A Klein bottle (non-orientable) painted in two colours: the flow needs no orientation.
TEST(Criteria, ColourOnKleinBottle) {
  // Figure-8 immersion of the Klein bottle; s goes around the tube's axis, t around the figure-8.
  const auto m = test_meshes::parametric(90, 40, true, true, true, [](double s, double t) {
    const double u = 2 * M_PI * s, v = 2 * M_PI * t, r = 2.0;
    const double w = r + std::cos(u / 2) * std::sin(v) - std::sin(u / 2) * std::sin(2 * v);
    return Vec3(w * std::cos(u), w * std::sin(u), std::sin(u / 2) * std::sin(v) + std::cos(u / 2) * std::sin(2 * v));
  });
  const double h = mean_edge(m);
  // Colour by angle around the z axis: red for angles in (-1, 1) radians.
  const Colours colours = paint(
      m, [](const Vec3& p) { return std::abs(std::atan2(p.y(), p.x())) < 1.0; }, Vec3(0.85, 0.15, 0.1),
      Vec3(0.1, 0.6, 0.3));
  const IntVector labels = label_faces(m, [](const Vec3& c) {
    const double a = std::atan2(c.y(), c.x());
    return std::abs(a) < 0.6 + 0.15 * std::sin(9 * c.z() + 3 * a) ? 0 : -1;  // the rest unlabelled
  });
  RefineOptions concavity;
  EXPECT_THROW(refine(m.V, m.F, labels, concavity), std::invalid_argument);
  RefineOptions options;
  options.criterion = Criterion::Colour;
  options.vertex_colours = colours;
  options.flow.balloon = 5.0;  // segment 0 grows until the colour edge holds it
  options.flow.max_steps = 2000;
  const RefineResult r = refine(m.V, m.F, labels, options);
  // Distance to the planes at angle +-1 around z, measured in the xy plane.
  const double d = mean_distance(r.curves, [](const Vec3& p) {
    const double a = std::abs(std::atan2(p.y(), p.x()));
    return p.head<2>().norm() * std::sin(a - 1.0);
  });
  EXPECT_LT(d, 0.5 * h) << d / h << " edges";
}

namespace {

// A tube with two necks: radius 0.45 at z = -0.6 and 0.6 at z = 0.6 (1 elsewhere).
test_meshes::Mesh two_necks(int around, int rings, double noise, unsigned seed) {
  auto m = flow_meshes::revolution(around, rings, [](double s) {
    const double z = 3 * s - 1.5;
    return Eigen::Vector2d(
        1 - 0.55 * std::exp(-(z + 0.6) * (z + 0.6) / 0.08) - 0.4 * std::exp(-(z - 0.6) * (z - 0.6) / 0.08), z);
  });
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const Vec3 radial = Vec3(m.V(v, 0), m.V(v, 1), 0).normalized();
    m.V.row(v) += u(rng) * radial;  // along the normal, up to the small profile slope
  }
  return m;
}

}  // namespace

// Two user curves on a tube with two necks settle each at its own neck; their lengths are the necks' perimeters.
TEST(Criteria, ConstrictionsFoundWithNoise) {
  const int rings = 90;
  const double h = 3.0 / rings;
  for (double amplitude : {0.0, 0.25, 0.5}) {
    const auto m = two_necks(60, rings, amplitude * h, 11);
    // Three bands: curves start at z = -0.25 and z = 0.95, off both necks.
    const IntVector labels = label_faces(m, [](const Vec3& c) { return c.z() < -0.25 ? 0 : (c.z() < 0.95 ? 1 : 2); });
    RefineOptions options;
    options.criterion = Criterion::Constriction;
    options.flow.max_steps = 4000;
    const RefineResult r = refine(m.V, m.F, labels, options);
    ASSERT_EQ(r.curves.curves.size(), 2u) << "noise " << amplitude;
    for (const auto& c : r.curves.curves) {
      double z = 0;
      for (const auto& p : c.points) z += p.xyz.z();
      z /= c.points.size();
      const bool lower = c.label_a == 0;
      const double neck_z = lower ? -0.6 : 0.6, neck_r = lower ? 0.45 : 0.6;
      EXPECT_NEAR(z, neck_z, 1.5 * h) << "noise " << amplitude << " h";
      // Perimeter within 3% on the smooth tube; noise roughens the surface and lengthens any curve on it (6%).
      const double tolerance = amplitude == 0 ? 0.03 : 0.06;
      EXPECT_NEAR(curve_length(c), 2 * M_PI * neck_r, tolerance * 2 * M_PI * neck_r) << "noise " << amplitude;
    }
  }
}
