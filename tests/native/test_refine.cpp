// Properties of the refinement flow: curve-shortening rates, constrictions, creases, topology events,
// junctions and odd cycles, energy decrease, points on faces, determinism, scheme agreement.
#include <gtest/gtest.h>

#include <set>

#include "flow_meshes.h"
#include "segrefine/refine.h"

using namespace segrefine;
using flow_meshes::label_faces;

namespace {

// Mean and max distance from the curve points to a predicate-defined target, and the point count.
struct Stats {
  double mean = 0, max = 0;
  int points = 0;
};
Stats distances(const ZeroLevelSet& z, const std::function<double(const Vec3&)>& distance) {
  Stats s;
  for (const auto& c : z.curves)
    for (const auto& p : c.points) {
      const double d = std::abs(distance(p.xyz));
      s.mean += d;
      s.max = std::max(s.max, d);
      ++s.points;
    }
  if (s.points) s.mean /= s.points;
  return s;
}

double total_length(const ZeroLevelSet& z) {
  double l = 0;
  for (const auto& c : z.curves) l += curve_length(c);
  return l;
}

void expect_points_on_faces(const Vertices& V, const Faces& F, const ZeroLevelSet& z) {
  for (const auto& c : z.curves)
    for (const auto& p : c.points) {
      ASSERT_GE(p.face, 0);
      EXPECT_NEAR(p.barycentric.sum(), 1.0, 1e-12);
      EXPECT_GE(p.barycentric.minCoeff(), -1e-12);
      const Vec3 q = p.barycentric(0) * Vec3(V.row(F(p.face, 0))) + p.barycentric(1) * Vec3(V.row(F(p.face, 1))) +
                     p.barycentric(2) * Vec3(V.row(F(p.face, 2)));
      EXPECT_LT((q - p.xyz).norm(), 1e-12);
    }
}

// Open tube z in [-1, 1], radius 1 - 0.5 exp(-z^2 / 0.18): its narrowest circle (radius 0.5) is at z = 0.
constexpr int kNeckRings = 60;
constexpr double kNeckRingSpacing = 2.0 / kNeckRings;
test_meshes::Mesh neck_tube() {
  return flow_meshes::revolution(48, kNeckRings, [](double s) {
    const double z = 2 * s - 1;
    return Eigen::Vector2d(1.0 - 0.5 * std::exp(-z * z / 0.18), z);
  });
}

// A loop around the tube at height z (label 0 below), and the options that carry it to the neck (g = 1).
IntVector neck_cut(const test_meshes::Mesh& m, double z) {
  return label_faces(m, [z](const Vec3& c) { return c.z() < z ? 0 : 1; });
}
RefineOptions neck_options() {
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.max_steps = 20000;
  return options;
}

test_meshes::Mesh square_grid(int n, double half) {
  auto m = test_meshes::grid(n, n);
  m.V.leftCols(2) = (m.V.leftCols(2).array() * 2 * half - half).matrix();
  return m;
}

// The mean distance of a run's curves from the z axis.
double disc_radius(const RefineResult& r) {
  return distances(r.curves, [](const Vec3& p) { return p.head<2>().norm(); }).mean;
}

// The paper's pure flow under g = 1 (constriction, no tube, no fidelity) run for flow time T at a fixed step (0.1 h^2
// explicit, h^2 semi-implicit, h the grid spacing): the mean radius about the origin of the curve as initialised
// (measured there, not from the face labels) and the run.
struct DiscFlow {
  double initial_radius;
  RefineResult end;
};
DiscFlow disc_flow(const test_meshes::Mesh& m, const IntVector& labels, Scheme scheme, double balloon, double h,
                   double T) {
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.scheme = scheme;
  options.flow.balloon = balloon;
  options.flow.convergence_tolerance = 0;  // a moving circle never stops: run a fixed time
  options.search = {0, 0};
  options.flow.max_steps = 0;
  const double initial = disc_radius(refine(m.V, m.F, labels, options));
  const double dt = scheme == Scheme::Explicit ? 0.1 * h * h : h * h;
  options.flow.time_step = dt;
  options.flow.max_steps = static_cast<int>(std::lround(T / dt));
  return {initial, refine(m.V, m.F, labels, options)};
}

}  // namespace

// Curve-shortening flow of a circle on a plane: r(t)^2 = r0^2 - 2t.
TEST(Refine, CircleShrinksAsCurveShorteningPredicts) {
  const int n = 80;
  const auto m = square_grid(n, 1.0);  // h = 0.025
  const double r0 = 0.5, h = 2.0 / n, T = 0.06;
  const IntVector labels = label_faces(m, [&](const Vec3& c) { return c.head<2>().norm() < r0 ? 1 : 0; });
  for (Scheme scheme : {Scheme::Explicit, Scheme::SemiImplicit}) {
    const DiscFlow run = disc_flow(m, labels, scheme, 0.0, h, T);
    const double predicted = std::sqrt(run.initial_radius * run.initial_radius - 2 * T);
    // Tolerance: a quarter of an edge on the radius (the grid's diagonals make the flow slightly anisotropic).
    EXPECT_NEAR(disc_radius(run.end), predicted, 0.25 * h)
        << (scheme == Scheme::Explicit ? "explicit" : "semi-implicit");
    EXPECT_EQ(run.end.curves.curves.size(), 1u);
    EXPECT_TRUE(run.end.curves.curves[0].closed);
    expect_points_on_faces(m.V, m.F, run.end.curves);
  }
}

// The balloon moves a front between a segment and the unlabelled region at nu g (Eq. 4 with one U): under g = 1
// a disc's radius follows dr/dt = nu - 1 / r, growing for nu = 4 and shrinking faster than by its curvature alone
// for nu = -2.
TEST(Refine, BalloonMovesTheFrontAtNuG) {
  const int n = 80;
  const auto m = square_grid(n, 1.0);
  const double r0 = 0.5, h = 2.0 / n, T = 0.06;
  const IntVector labels = label_faces(m, [&](const Vec3& c) { return c.head<2>().norm() < r0 ? 0 : -1; });
  for (Scheme scheme : {Scheme::Explicit, Scheme::SemiImplicit})
    for (double nu : {4.0, -2.0}) {
      const DiscFlow run = disc_flow(m, labels, scheme, nu, h, T);
      double predicted = run.initial_radius;
      for (int k = 0; k < 1000; ++k) predicted += T / 1000 * (nu - 1 / predicted);
      EXPECT_NEAR(disc_radius(run.end), predicted, 0.25 * h)
          << (scheme == Scheme::Explicit ? "explicit" : "semi-implicit") << ", nu " << nu;
      ASSERT_EQ(run.end.curves.curves.size(), 1u);
    }
}

// A loop on a tube with a neck settles at the narrowest circumference (g = 1).
TEST(Refine, LoopSettlesAtTheNeck) {
  const auto m = neck_tube();
  const double h = kNeckRingSpacing;
  const IntVector labels = neck_cut(m, 0.45);
  const RefineResult r = refine(m.V, m.F, labels, neck_options());
  EXPECT_TRUE(r.report.converged) << r.report.reason;
  const Stats s = distances(r.curves, [](const Vec3& p) { return p.z(); });
  EXPECT_LT(s.max, h) << "within one edge length of the neck";
  EXPECT_EQ(r.curves.curves.size(), 1u);
}

// Two cylinders joined by a flat step: a jagged boundary 2-4 rings above the concave crease ends on it.
TEST(Refine, JaggedBoundaryMovesOntoConcaveCrease) {
  // Profile by arc length: big cylinder (r = 1, z in [-1, 0]), annulus (z = 0, r 1 -> 0.5), small cylinder
  // (r = 0.5, z in [0, 1]); uniform spacing puts the crease (r = 0.5, z = 0) on a ring of vertices.
  const int rings = 100;  // total profile length 2.5: h = 0.025 along the profile
  const auto m = flow_meshes::revolution(80, rings, [](double s) {
    const double a = 2.5 * s;
    if (a < 1) return Eigen::Vector2d(1.0, a - 1);
    if (a < 1.5) return Eigen::Vector2d(1.0 - (a - 1), 0.0);
    return Eigen::Vector2d(0.5, a - 1.5);
  });
  const double h = 0.025;
  const IntVector labels = label_faces(m, [&](const Vec3& c) {
    const double angle = std::atan2(c.y(), c.x());
    const double offset = (2 + 2 * (std::sin(7 * angle) > 0 ? 1 : 0) + (std::cos(23 * angle) > 0.5 ? 1 : 0)) * h;
    return (c.z() > offset && c.head<2>().norm() < 0.75) ? 1 : 0;
  });
  RefineOptions options;
  options.flow.max_steps = 2000;
  options.progress = [](double, const ZeroLevelSet&) { return true; };
  const RefineResult r = refine(m.V, m.F, labels, options);
  RefineOptions no_flow = options;
  no_flow.flow.max_steps = 0;
  no_flow.search.width = 0;  // the input's boundary itself
  const RefineResult start = refine(m.V, m.F, labels, no_flow);
  const auto crease_distance = [](const Vec3& p) { return Eigen::Vector2d(p.head<2>().norm() - 0.5, p.z()).norm(); };
  const Stats s = distances(r.curves, crease_distance);
  EXPECT_LT(s.mean, 0.5 * h) << "mean distance to the crease, in edge lengths: " << s.mean / h;
  EXPECT_LT(total_length(r.curves), total_length(start.curves)) << "shorter";
  EXPECT_LT(r.report.energy_after, r.report.energy_before);
  // Energy never increases by more than reinitialisation noise (1% of J) between periods.
  double previous = r.report.energy_before;
  for (double J : r.report.energy_history) {
    EXPECT_LT(J, previous * 1.01 + 1e-12);
    previous = std::min(previous, J);
  }
  expect_points_on_faces(m.V, m.F, r.curves);
}

// A boundary already on a sharp concave crease stays within half an edge of it (numerical note 8b).
TEST(Refine, GoodBoundaryOnCreaseStays) {
  const int rings = 100;
  const auto m = flow_meshes::revolution(80, rings, [](double s) {
    const double a = 2.5 * s;
    if (a < 1) return Eigen::Vector2d(1.0, a - 1);
    if (a < 1.5) return Eigen::Vector2d(1.0 - (a - 1), 0.0);
    return Eigen::Vector2d(0.5, a - 1.5);
  });
  const double h = 0.025;
  const IntVector labels =
      label_faces(m, [](const Vec3& c) { return (c.z() > 0 && c.head<2>().norm() < 0.75) ? 1 : 0; });
  RefineOptions options;
  options.flow.max_steps = 1000;
  const RefineResult r = refine(m.V, m.F, labels, options);
  const Stats s =
      distances(r.curves, [](const Vec3& p) { return Eigen::Vector2d(p.head<2>().norm() - 0.5, p.z()).norm(); });
  EXPECT_LT(s.max, 0.5 * h);
}

// Three sectors of a disc meeting at its centre, and five sectors around a tube (an odd cycle without junctions):
// the multi-phase flow keeps a partition, every vertex has exactly one label, curves meet at one junction.
TEST(Refine, JunctionAndOddCycleKeepAPartition) {
  const auto disc = square_grid(40, 1.0);
  const IntVector sectors = label_faces(disc, [](const Vec3& c) {
    const double a = std::atan2(c.y(), c.x()) + M_PI;  // [0, 2 pi]
    return std::min(2, static_cast<int>(a / (2 * M_PI / 3)));
  });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.max_steps = 200;
  const RefineResult r = refine(disc.V, disc.F, sectors, options);
  std::set<int> seen(r.vertex_labels.data(), r.vertex_labels.data() + r.vertex_labels.size());
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2}));
  EXPECT_EQ(r.curves.junctions.size(), 1u);
  EXPECT_EQ(r.curves.curves.size(), 3u);
  for (const auto& c : r.curves.curves) EXPECT_FALSE(c.closed);
  expect_points_on_faces(disc.V, disc.F, r.curves);

  const auto tube = flow_meshes::revolution(50, 20, [](double s) { return Eigen::Vector2d(1.0, s); });
  const IntVector five = label_faces(tube, [](const Vec3& c) {
    return std::min(4, static_cast<int>((std::atan2(c.y(), c.x()) + M_PI) / (2 * M_PI / 5)));
  });
  RefineOptions single = options;
  single.single_level_set = true;
  EXPECT_THROW(refine(tube.V, tube.F, five, single), std::invalid_argument);
  const RefineResult odd = refine(tube.V, tube.F, five, options);
  EXPECT_EQ(odd.curves.curves.size(), 5u);
  std::set<int> five_seen(odd.vertex_labels.data(), odd.vertex_labels.data() + odd.vertex_labels.size());
  EXPECT_EQ(five_seen.size(), 5u);
}

// Topology events: a circle on a plane shrinks under curvature flow until its segment vanishes cleanly.
TEST(Refine, SegmentVanishesCleanly) {
  const auto m = square_grid(40, 1.0);
  const IntVector labels = label_faces(m, [](const Vec3& c) { return c.head<2>().norm() < 0.2 ? 1 : 0; });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.max_steps = 400;
  options.search = {0, 0};  // the paper's pure flow shrinks the disc away (the default keeps a core of every segment)
  const RefineResult r = refine(m.V, m.F, labels, options);
  EXPECT_TRUE(r.curves.curves.empty());
  EXPECT_EQ((r.face_labels.array() == 1).count(), 0);
  ASSERT_EQ(r.report.events.size(), 1u);
  EXPECT_EQ(r.report.events[0].kind, "vanished");
  EXPECT_EQ(r.report.events[0].label, 1);
  EXPECT_LT(r.report.events[0].step, r.report.steps) << "recorded when it vanished, before convergence was seen";
  EXPECT_TRUE(r.report.converged);

  // The single level set reports it too, at the last step (its phases are colours, not segments).
  RefineOptions single = options;
  single.single_level_set = true;
  const RefineResult one = refine(m.V, m.F, labels, single);
  ASSERT_EQ(one.report.events.size(), 1u);
  EXPECT_EQ(one.report.events[0].kind, "vanished");
  EXPECT_EQ(one.report.events[0].label, 1);
  EXPECT_EQ(one.report.events[0].step, one.report.steps);

  options.flow.keep_segments = true;
  const RefineResult kept = refine(m.V, m.F, labels, options);
  EXPECT_GE((kept.vertex_labels.array() == 1).count(), 1);
  EXPECT_GE((kept.face_labels.array() == 1).count(), 1) << "kept in the face labels too";
  EXPECT_TRUE(kept.report.events.empty());

  // A segment of one face owns no vertex (each vertex takes its majority label): reported as vanished at step 0.
  IntVector speck = IntVector::Zero(m.F.rows());
  speck(m.F.rows() / 2 + 7) = 2;
  RefineOptions short_run;
  short_run.flow.max_steps = 1;
  const RefineResult gone = refine(m.V, m.F, speck, short_run);
  ASSERT_EQ(gone.report.events.size(), 1u);
  EXPECT_EQ(gone.report.events[0].kind, "vanished");
  EXPECT_EQ(gone.report.events[0].label, 2);
  EXPECT_EQ(gone.report.events[0].step, 0);
}

// A dumbbell-shaped region splits into two (the paper's Fig. 5) and two nearby discs merge.
TEST(Refine, SplitAndMerge) {
  const auto m = square_grid(60, 1.0);
  // Two discs of radius 0.3 joined by a thin bar: curvature flow pinches the bar.
  const IntVector dumbbell = label_faces(m, [](const Vec3& c) {
    const bool discs =
        (c.head<2>() - Eigen::Vector2d(-0.5, 0)).norm() < 0.3 || (c.head<2>() - Eigen::Vector2d(0.5, 0)).norm() < 0.3;
    return (discs || (std::abs(c.y()) < 0.04 && std::abs(c.x()) < 0.5)) ? 1 : 0;
  });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.time_step = 1e-4;
  options.flow.max_steps = 170;  // t = 0.017: the bar (half-width 0.04) has pinched, the discs (r = 0.3) remain
  options.flow.convergence_tolerance = 0;
  const RefineResult split = refine(m.V, m.F, dumbbell, options);
  EXPECT_EQ(split.curves.curves.size(), 2u);
  ASSERT_FALSE(split.report.events.empty());
  EXPECT_EQ(split.report.events[0].kind, "split");
  RefineOptions single = options;
  single.single_level_set = true;
  const RefineResult split_single = refine(m.V, m.F, dumbbell, single);
  ASSERT_FALSE(split_single.report.events.empty());
  EXPECT_EQ(split_single.report.events[0].kind, "split");

  // Two discs 1.5 edges apart, grown towards each other by the balloon force: they merge into one.
  const IntVector pair = label_faces(m, [](const Vec3& c) {
    return ((c.head<2>() - Eigen::Vector2d(-0.2, 0)).norm() < 0.17 ||
            (c.head<2>() - Eigen::Vector2d(0.2, 0)).norm() < 0.17)
               ? 1
               : 0;
  });
  RefineOptions grow = options;
  grow.flow.balloon = 0.0;
  grow.flow.max_steps = 0;
  EXPECT_EQ(refine(m.V, m.F, pair, grow).curves.curves.size(), 2u);
  // The balloon grows phase 1 and 0 alike unless one is unlabelled: make the outside unlabelled (-1).
  IntVector pair_unlabelled = pair;
  for (Eigen::Index f = 0; f < pair.size(); ++f) pair_unlabelled(f) = pair(f) == 1 ? 1 : -1;
  grow.flow.balloon = 30.0;   // against phase -1 the front moves at nu / 2: outgrows the curvature 1 / 0.17
  grow.flow.max_steps = 220;  // t = 0.022
  const RefineResult merged = refine(m.V, m.F, pair_unlabelled, grow);
  EXPECT_EQ(merged.curves.curves.size(), 1u);
  ASSERT_FALSE(merged.report.events.empty());
  EXPECT_EQ(merged.report.events[0].kind, "merged");
}

TEST(Refine, DeterministicAndSchemesAgree) {
  const auto m = neck_tube();
  const double h = kNeckRingSpacing;
  const IntVector labels = neck_cut(m, 0.3);
  RefineOptions options = neck_options();
  options.flow.scheme = Scheme::SemiImplicit;  // the explicit default is the run compared with below
  // The paper's pure flow: under the default energy the semi-implicit scheme settles 0.3 edges further from this
  // shallow neck than the explicit one (docs/design.md, "Refinement energy").
  options.search = {0, 0};
  const RefineResult a = refine(m.V, m.F, labels, options);
  const RefineResult b = refine(m.V, m.F, labels, options);
  ASSERT_EQ(a.curves.curves.size(), b.curves.curves.size());
  for (size_t i = 0; i < a.curves.curves.size(); ++i)
    for (size_t j = 0; j < a.curves.curves[i].points.size(); ++j)
      EXPECT_EQ(a.curves.curves[i].points[j].xyz, b.curves.curves[i].points[j].xyz);
  EXPECT_EQ(a.face_labels, b.face_labels);

  RefineOptions explicit_options = options;
  explicit_options.flow.scheme = Scheme::Explicit;
  const RefineResult e = refine(m.V, m.F, labels, explicit_options);
  EXPECT_TRUE(a.report.converged);
  EXPECT_TRUE(e.report.converged);
  const Stats sa = distances(a.curves, [](const Vec3& p) { return p.z(); });
  const Stats se = distances(e.curves, [](const Vec3& p) { return p.z(); });
  EXPECT_NEAR(sa.mean, se.mean, 0.25 * h) << "both schemes settle at the same place (within a quarter edge)";
}

TEST(Refine, RejectsBadLabelsAndOptions) {
  const auto m = square_grid(4, 1.0);
  IntVector labels = IntVector::Zero(m.F.rows());
  RefineOptions options;
  EXPECT_THROW(refine(m.V, m.F, IntVector::Zero(3), options), std::invalid_argument);
  labels(2) = -5;
  EXPECT_THROW(refine(m.V, m.F, labels, options), std::invalid_argument);
  labels(2) = 0;
  options.flow.band_rings = 1;
  EXPECT_THROW(refine(m.V, m.F, labels, options), std::invalid_argument);
  options = {};
  options.criterion = Criterion::Custom;
  options.indicator = Vector::Constant(m.V.rows(), 2.0);
  EXPECT_THROW(refine(m.V, m.F, labels, options), std::invalid_argument);
}

TEST(Refine, AutomaticStepCapDependsOnTheScheme) {
  const auto m = square_grid(12, 1.0);
  const IntVector labels = label_faces(m, [](const Vec3& c) { return c.norm() < 0.5 ? 1 : 0; });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.convergence_tolerance = 0;  // run to the cap
  EXPECT_EQ(options.flow.max_steps, -1);
  const RefineResult e = refine(m.V, m.F, labels, options);
  EXPECT_EQ(e.report.max_steps, kAutomaticExplicitSteps);
  EXPECT_LE(e.report.steps, kAutomaticExplicitSteps);
  options.flow.scheme = Scheme::SemiImplicit;
  options.flow.max_steps = -1;
  options.flow.keep_segments = true;  // the disc shrinks to a vertex and stays: the run reaches the cap
  const RefineResult s = refine(m.V, m.F, labels, options);
  EXPECT_EQ(s.report.max_steps, kAutomaticSemiImplicitSteps);
  options.flow.max_steps = -2;
  EXPECT_THROW(refine(m.V, m.F, labels, options), std::invalid_argument);
  options.flow.max_steps = 10;
  options.flow.explicit_stability = 1.5;
  EXPECT_THROW(refine(m.V, m.F, labels, options), std::invalid_argument);
}

// A balloon front's travel takes steps in proportion to distance / (|nu| dt): the automatic cap makes room for
// crossing the bounding box's diagonal twice (at most 100x the base), and only where a balloon front exists.
TEST(Refine, AutomaticStepCapMakesRoomForBalloonTravel) {
  const auto m = square_grid(40, 1.0);
  const double diagonal = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  const IntVector disc = label_faces(m, [](const Vec3& c) { return c.norm() < 0.5 ? 0 : -1; });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  for (const double balloon : {0.5, -0.001}) {
    options.flow.balloon = balloon;
    options.flow.max_steps = -1;
    const RefineResult r = refine(m.V, m.F, disc, options);
    const double travel = std::ceil(2 * diagonal / (std::abs(balloon) * r.report.time_step));
    EXPECT_GT(travel, kAutomaticExplicitSteps) << "the base cap would stop the travel (nu " << balloon << ")";
    EXPECT_EQ(r.report.max_steps, std::min(travel, 100.0 * kAutomaticExplicitSteps)) << "nu " << balloon;
    if (balloon < 0) EXPECT_EQ(r.report.max_steps, 100 * kAutomaticExplicitSteps) << "a weak balloon: the bound";
    EXPECT_TRUE(r.report.converged) << "nu " << balloon << ": " << r.report.reason;
  }
  // Between two labelled segments the balloon cancels: nothing travels, the base cap stays.
  const IntVector halves = label_faces(m, [](const Vec3& c) { return c.x() < 0 ? 0 : 1; });
  const RefineResult r = refine(m.V, m.F, halves, options);
  EXPECT_EQ(r.report.max_steps, kAutomaticExplicitSteps);
}

// Under the constriction criterion a loop travels to its neck by curve shortening, outside the search tube: the
// automatic cap makes room for kCurvatureTravelTime diagonal^2 of flow time; under concavity the base cap stays.
TEST(Refine, AutomaticStepCapMakesRoomForCurvatureTravel) {
  const auto m = square_grid(120, 1.0);
  const double diagonal = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  const IntVector halves = label_faces(m, [](const Vec3& c) { return c.x() < 0.01 ? 0 : 1; });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  const RefineResult r = refine(m.V, m.F, halves, options);
  const double travel = std::ceil(kCurvatureTravelTime * diagonal * diagonal / r.report.time_step);
  EXPECT_GT(travel, kAutomaticExplicitSteps) << "the base cap would stop a loop's travel on this grid";
  EXPECT_EQ(r.report.max_steps, travel);
  EXPECT_TRUE(r.report.converged) << r.report.reason;
  options.criterion = Criterion::Concavity;
  EXPECT_EQ(refine(m.V, m.F, halves, options).report.max_steps, kAutomaticExplicitSteps);
}

TEST(Refine, SmallBandOnALargeMeshGivesTheCurve) {
  // A long tube (19 200 vertices) cut once: the bands cover about 3% of the mesh, so the curves are extracted from
  // the bands alone. The loop around a cylinder is a geodesic: it stays where it starts, one closed curve.
  const auto m = flow_meshes::revolution(48, 400, [](double s) { return Eigen::Vector2d(1.0, 20 * s - 10); });
  const double h = 2 * M_PI / 48;
  const IntVector labels = label_faces(m, [](const Vec3& c) { return c.z() < 0.01 ? 0 : 1; });
  RefineOptions options;
  options.criterion = Criterion::Constriction;
  options.flow.max_steps = 200;
  const RefineResult r = refine(m.V, m.F, labels, options);
  EXPECT_LT(4 * r.report.max_band_size, m.V.rows());
  ASSERT_EQ(r.curves.curves.size(), 1u);
  EXPECT_TRUE(r.curves.curves[0].closed);
  const Stats s = distances(r.curves, [](const Vec3& p) { return p.z(); });
  EXPECT_LT(s.max, h) << "within an edge of z = 0";
  EXPECT_NEAR(total_length(r.curves), 2 * M_PI, 0.02 * 2 * M_PI) << "the circle, to 2% (a 48-gon's chords)";
  expect_points_on_faces(m.V, m.F, r.curves);
}
