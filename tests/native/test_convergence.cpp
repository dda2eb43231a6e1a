// ConvergenceMonitor (convergence.h): crossings that jitter along their edges while no vertex changes phase and J
// does not fall end a run; the same jitter with J still falling does not.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flow_meshes.h"
#include "segrefine/convergence.h"
#include "segrefine/labels.h"

using namespace segrefine;

namespace {

struct JitterCase {
  test_meshes::Mesh mesh;
  DifferentialOperators ops;
  IntVector phases;
  double h;
};

// A grid cut down the middle of a column of faces, so every vertex is at least half a spacing from the cut.
JitterCase jitter_case(int n) {
  JitterCase c{test_meshes::grid(n, n), {}, {}, 1.0 / n};
  const double cut = 0.5 + 0.5 / n;
  const IntVector labels = flow_meshes::label_faces(c.mesh, [&](const Vec3& x) { return x.x() < cut ? 0 : 1; });
  c.ops = build_operators(c.mesh.V, c.mesh.F, {}, OperatorOptions{false, false});
  c.phases = vertex_labels_from_faces(c.mesh.V, c.mesh.F, c.ops.topology, labels);
  return c;
}

// The cut with every vertex's distance to it off by up to 0.3 spacings, fresh each call: the crossings slide along
// their edges by up to 0.6 spacings from one period to the next, and no vertex changes side.
ZeroLevelSet jittered_cut(const JitterCase& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> noise(-0.3 * c.h, 0.3 * c.h);
  const double cut = 0.5 + 0.5 * c.h;
  Vector d(c.mesh.V.rows());
  for (Eigen::Index v = 0; v < d.size(); ++v) d(v) = c.mesh.V(v, 0) - cut + noise(rng);
  return extract_zero_level_set(c.mesh.V, c.mesh.F, c.ops.topology, c.phases,
                                [&](int v, int phase) { return phase == 0 ? d(v) : -d(v); });
}

// Periods of 40 steps of 0.05 h^2 (a mesh of slivers' explicit step) until the monitor reports stationary; -1 if it
// does not within `periods`. J falls by `decrease` (relative) each period.
int periods_to_stationary(double decrease, int periods) {
  const JitterCase c = jitter_case(24);
  const Vector g = Vector::Ones(c.mesh.V.rows());
  LevelSetFlow flow(c.mesh.V, c.mesh.F, c.ops, g, c.phases, 2, FlowOptions{});
  std::mt19937 rng(3);
  FlowOptions options;
  double energy = 1.0;
  ConvergenceMonitor monitor(c.mesh.V, c.ops.topology, options, jittered_cut(c, rng), energy, c.h);
  for (int k = 1; k <= periods; ++k) {
    energy *= 1 - decrease;
    if (monitor.end_period(jittered_cut(c, rng), energy, 40 * 0.05 * c.h * c.h, flow)) return k;
  }
  return -1;
}

}  // namespace

TEST(Convergence, CrossingsJitteringInPlaceWithTheLabelsStillEndTheRun) {
  const int periods = periods_to_stationary(0.0, 40);
  EXPECT_GT(periods, 0) << "a full window of unchanged labels and J is stationary";
  EXPECT_LE(periods, 12) << "the window is 10 periods, then 2 quiet periods in a row";
}

TEST(Convergence, CrossingsJitteringWhileJFallsDoNotEndTheRun) { EXPECT_EQ(periods_to_stationary(0.01, 40), -1); }
