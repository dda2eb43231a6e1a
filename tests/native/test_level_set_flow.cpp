// LevelSetFlow (level_set_flow.h): a two-phase interface stepped once (detail::FlowSwitches) gives
// the flow of stepping both of its sides.
#include <gtest/gtest.h>

#include <cmath>

#include "flow_meshes.h"
#include "segrefine/concavity.h"
#include "segrefine/labels.h"
#include "segrefine/level_set_flow.h"

using namespace segrefine;

namespace {

// Largest |phi| difference between two flows over every vertex and phase, and the vertices whose phase differs.
struct Difference {
  double phi = 0;
  int phases = 0;
};
Difference compare(const LevelSetFlow& a, const LevelSetFlow& b, int num_vertices) {
  Difference d;
  for (int v = 0; v < num_vertices; ++v) {
    d.phases += a.vertex_phases()(v) != b.vertex_phases()(v);
    for (int p = 0; p < a.num_phases(); ++p) d.phi = std::max(d.phi, std::abs(a.phi(v, p) - b.phi(v, p)));
  }
  return d;
}

}  // namespace

// A bumpy, jittered grid cut into quadrants (a four-phase junction, long two-phase interfaces) with a disc inside
// one quadrant (a closed two-phase loop), g from concavity; balloon phases differ, so the balloon's share on the
// mirrored rows is exercised too.
TEST(LevelSetFlow, TwoPhaseInterfacesSteppedOnceGiveTheSameFlow) {
  const int n = 48;
  auto m = test_meshes::grid(n, n);
  test_meshes::jitter_grid(m, n, n, 0.3, 7);
  test_meshes::lift(m, [](double x, double y) { return 0.04 * std::sin(9 * x) * std::sin(7 * y); });
  const IntVector labels = flow_meshes::label_faces(m, [](const Vec3& c) {
    if ((c - Vec3(0.27, 0.73, c.z())).norm() < 0.13) return 4;
    return (c.x() < 0.5 ? 0 : 1) + (c.y() < 0.5 ? 0 : 2);
  });
  const DifferentialOperators ops = build_operators(m.V, m.F, {}, OperatorOptions{false, false});
  const Vector g = concavity_indicator(m.V, m.F, ops, ConcavityOptions{});
  const IntVector phases = vertex_labels_from_faces(m.V, m.F, ops.topology, labels);
  const int num_vertices = static_cast<int>(m.V.rows());

  for (const double balloon : {0.0, 0.3}) {
    FlowOptions options;
    options.balloon = balloon;
    detail::FlowSwitches both;
    both.evolve_interfaces_once = false;
    const std::vector<char> balloon_phase = {1, 0, 1, 0, 1};
    LevelSetFlow a(m.V, m.F, ops, g, phases, 5, options, balloon_phase);
    LevelSetFlow b(m.V, m.F, ops, g, phases, 5, options, balloon_phase, {}, both);
    EXPECT_EQ(b.mirrored_rows(), 0);
    EXPECT_EQ(a.evolved_rows() + a.mirrored_rows(), b.evolved_rows());
    EXPECT_GT(a.mirrored_rows(), b.evolved_rows() / 4) << "most interface rows are two-phase";
    for (int step = 1; step <= 240; ++step) {
      a.step();
      b.step();
      if (step % 40 == 0 || a.band_exhausted() || b.band_exhausted()) {
        a.reinitialise();
        b.reinitialise();
      }
    }
    const Difference d = compare(a, b, num_vertices);
    // Mirroring is exact without the balloon (the flow is odd in phi); with it the two ways round the balloon's
    // share differ by rounding.
    EXPECT_LE(d.phi, (balloon == 0 ? 1e-12 : 1e-9) * a.mean_edge_length()) << "balloon " << balloon;
    EXPECT_EQ(d.phases, 0) << "balloon " << balloon;
    int moved = 0;
    for (int v = 0; v < num_vertices; ++v) moved += a.vertex_phases()(v) != phases(v);
    EXPECT_GT(moved, 20) << "the flow moved the curves (balloon " << balloon << ")";
  }
}
