#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "segrefine/fast_marching.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

int center_vertex(int n) { return (n / 2) * (n + 1) + n / 2; }

// Largest and mean |computed - exact| from the centre of an n x n grid.
std::pair<double, double> point_seed_error(int n, double jitter) {
  auto mesh = test_meshes::grid(n, n);
  if (jitter > 0) test_meshes::jitter_grid(mesh, n, n, jitter, 7);
  const auto t = build_topology(mesh.V, mesh.F);
  const int s = center_vertex(n);
  const Vector d = fast_marching(mesh.V, mesh.F, t, {{s, 0.0}});
  EXPECT_EQ(d[s], 0.0);
  double worst = 0, mean = 0;
  for (int v = 0; v < t.num_vertices; ++v) {
    EXPECT_TRUE(std::isfinite(d[v])) << "vertex " << v;
    const double e = std::abs(d[v] - (mesh.V.row(v) - mesh.V.row(s)).norm());
    worst = std::max(worst, e);
    mean += e / t.num_vertices;
  }
  return {worst, mean};
}

}  // namespace

// First order near a point source: the largest error (in the far corners, where the error of the unresolved source
// accumulates) stays within 1.5 edge lengths (measured 0.4-1.05 h), and the mean error shrinks with h.
TEST(FastMarching, PointSeedOnGridsConvergesToEuclidean) {
  for (double jitter : {0.0, 0.3}) {
    double previous = INFINITY;
    for (int n : {20, 40, 160}) {  // the mean is not monotone at every step (40 -> 80 holds still on the regular grid)
      const auto [worst, mean] = point_seed_error(n, jitter);
      EXPECT_LT(worst, 1.5 / n) << "n " << n << " jitter " << jitter;
      EXPECT_LT(mean, 0.75 * previous) << "n " << n << " jitter " << jitter;
      previous = mean;
    }
  }
}

TEST(FastMarching, GreatCircleDistanceOnIcosphere) {
  double previous = INFINITY;
  for (int level : {3, 4, 5}) {
    const auto mesh = test_meshes::icosphere(level);
    const auto t = build_topology(mesh.V, mesh.F);
    const Vector d = fast_marching(mesh.V, mesh.F, t, {{0, 0.0}});
    const Vec3 p0 = mesh.V.row(0);
    double worst = 0;  // relative error, away from the seed where the point source is not resolved
    for (Eigen::Index v = 0; v < d.size(); ++v) {
      const double exact = std::acos(std::clamp(p0.dot(Vec3(mesh.V.row(v))), -1.0, 1.0));
      if (exact > 0.5) worst = std::max(worst, std::abs(d[v] - exact) / exact);
    }
    EXPECT_LT(worst, 0.065) << "level " << level;  // measured 0.061, 0.041, 0.027
    EXPECT_LT(worst, 0.8 * previous) << "level " << level;
    previous = worst;
  }
}

// Distance to a circle, inside (a converging front with a shock at the centre) and outside.
TEST(FastMarching, DistanceToCircleZeroSet) {
  for (double jitter : {0.0, 0.3}) {
    double previous = INFINITY, previous_band = INFINITY;
    for (int n : {20, 40, 80}) {
      auto mesh = test_meshes::grid(n, n);
      if (jitter > 0) test_meshes::jitter_grid(mesh, n, n, jitter, 5);
      const auto t = build_topology(mesh.V, mesh.F);
      Vector phi(t.num_vertices);
      for (int v = 0; v < t.num_vertices; ++v) phi[v] = (Vec3(mesh.V.row(v)) - Vec3(0.5, 0.5, 0)).norm() - 0.3;
      const Vector d = distance_to_zero_set(mesh.V, mesh.F, t, phi);
      const double h = 1.0 / n;
      double worst = 0, worst_band = 0;  // everywhere, and within 5 edges of the circle (a narrow band)
      for (int v = 0; v < t.num_vertices; ++v) {
        ASSERT_TRUE(std::isfinite(d[v]));
        const double e = std::abs(d[v] - std::abs(phi[v]));
        worst = std::max(worst, e);
        if (std::abs(phi[v]) < 5 * h) worst_band = std::max(worst_band, e);
      }
      // Measured: everywhere 0.55-0.82 h (the centre's shock), in the band 0.35 h down to 0.08 h.
      EXPECT_LT(worst, 1.0 * h) << "n " << n << " jitter " << jitter;
      EXPECT_LT(worst_band, 0.4 * h) << "n " << n << " jitter " << jitter;
      EXPECT_LT(worst, 0.8 * previous) << "n " << n << " jitter " << jitter;
      EXPECT_LT(worst_band, 0.6 * previous_band) << "n " << n << " jitter " << jitter;
      previous = worst;
      previous_band = worst_band;
    }
  }
}

TEST(FastMarching, MaxDistanceLimitsTheTouchedSet) {
  const int n = 60;
  const auto mesh = test_meshes::grid(n, n);
  const auto t = build_topology(mesh.V, mesh.F);
  const int s = center_vertex(n);
  const Vector full = fast_marching(mesh.V, mesh.F, t, {{s, 0.0}});
  const double limit = 0.1;
  Vector d = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  for (int round = 0; round < 2; ++round) {  // the second call reuses the reset vector and workspace
    fast_marching(mesh.V, mesh.F, t, {{s, 0.0}}, limit, nullptr, d, touched, workspace);
    int inside = 0;
    for (int v = 0; v < t.num_vertices; ++v) {
      if (full[v] <= limit) {
        ++inside;
        EXPECT_EQ(d[v], full[v]) << "vertex " << v;
      } else {
        EXPECT_EQ(d[v], INFINITY) << "vertex " << v;
      }
    }
    EXPECT_EQ(static_cast<int>(touched.size()), inside);
    EXPECT_LT(inside, t.num_vertices / 10);
    for (int v : touched) d[v] = INFINITY;
  }
}

// The workspace's table of faces follows the mesh it is called with: alternating between two meshes of the same
// size (same faces, moved vertices) gives each its own distances.
TEST(FastMarching, WorkspaceFollowsTheMesh) {
  const int n = 30;
  auto jittered = test_meshes::grid(n, n);
  test_meshes::jitter_grid(jittered, n, n, 0.3, 9);
  const test_meshes::Mesh meshes[2] = {test_meshes::grid(n, n), jittered};
  const MeshTopology topologies[2] = {build_topology(meshes[0].V, meshes[0].F),
                                      build_topology(meshes[1].V, meshes[1].F)};
  const int s = center_vertex(n);
  Vector d = Vector::Constant(topologies[0].num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  for (int i : {0, 1, 0}) {
    const auto& [V, F] = meshes[i];
    fast_marching(V, F, topologies[i], {{s, 0.0}}, INFINITY, nullptr, d, touched, workspace);
    const Vector expected = fast_marching(V, F, topologies[i], {{s, 0.0}});
    for (int v = 0; v < topologies[i].num_vertices; ++v)
      EXPECT_EQ(d[v], expected[v]) << "mesh " << i << " vertex " << v;
    for (int v : touched) d[v] = INFINITY;
  }
}

TEST(FastMarching, InactiveVerticesBlockTheMarch) {
  const int n = 20;
  const auto mesh = test_meshes::grid(n, n);
  const auto t = build_topology(mesh.V, mesh.F);
  std::vector<char> active(t.num_vertices, 1);
  for (int v = 0; v < t.num_vertices; ++v)
    if (std::abs(mesh.V(v, 0) - 0.5) < 1e-9) active[v] = 0;  // a wall at x = 0.5
  const Vector d = fast_marching(mesh.V, mesh.F, t, {{0, 0.0}}, INFINITY, &active);
  for (int v = 0; v < t.num_vertices; ++v) {
    if (mesh.V(v, 0) < 0.5 - 1e-9)
      EXPECT_TRUE(std::isfinite(d[v]));
    else
      EXPECT_EQ(d[v], INFINITY) << "vertex " << v;
  }
}

TEST(FastMarching, SeedsKeepTheirValuesAndTheSmallerOfDuplicates) {
  const auto mesh = test_meshes::grid(10, 10);
  const auto t = build_topology(mesh.V, mesh.F);
  const Vector d = fast_marching(mesh.V, mesh.F, t, {{0, 0.0}, {1, 0.5}, {1, 0.25}});
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(d[1], 0.25);  // larger than the marched 0.1, but a seed is taken as given
  EXPECT_THROW(fast_marching(mesh.V, mesh.F, t, {{-1, 0.0}}), std::invalid_argument);
  EXPECT_THROW(fast_marching(mesh.V, mesh.F, t, {{0, -1.0}}), std::invalid_argument);
}

// Reinitialises phi on an n x n grid; returns the largest move of a zero crossing of sign(phi) * distance along its
// edge (as a fraction of the edge), counts the crossed edges and gives the largest | distance - |phi| | at their ends.
namespace {

double reinitialised_crossing_shift(int n, double jitter, const std::function<double(const Vec3&)>& phi_at,
                                    int* crossed = nullptr, double* worst_end_error = nullptr) {
  auto mesh = test_meshes::grid(n, n);
  if (jitter > 0) test_meshes::jitter_grid(mesh, n, n, jitter, 3);
  const auto t = build_topology(mesh.V, mesh.F);
  Vector phi(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) phi[v] = phi_at(mesh.V.row(v));
  const Vector d = distance_to_zero_set(mesh.V, mesh.F, t, phi);
  double worst = 0;
  if (crossed) *crossed = 0;
  if (worst_end_error) *worst_end_error = 0;
  for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
    const int a = t.edges(e, 0), b = t.edges(e, 1);
    if ((phi[a] < 0) == (phi[b] < 0)) continue;
    if (crossed) ++*crossed;
    if (worst_end_error)
      *worst_end_error =
          std::max({*worst_end_error, std::abs(d[a] - std::abs(phi[a])), std::abs(d[b] - std::abs(phi[b]))});
    const double sa = phi[a] < 0 ? -d[a] : d[a], sb = phi[b] < 0 ? -d[b] : d[b];
    worst = std::max(worst, std::abs(phi[a] / (phi[a] - phi[b]) - sa / (sa - sb)));
  }
  return worst;
}

}  // namespace

// A zero line of a linear phi on a planar mesh (any triangulation): the seeded distances are exact and every crossing
// stays where it was (to rounding).
TEST(FastMarching, ReinitialisationKeepsTheZeroSet) {
  for (double jitter : {0.0, 0.3}) {
    int crossed = 0;
    double end_error = 0;
    const double shift = reinitialised_crossing_shift(
        30, jitter, [](const Vec3& x) { return 0.8 * x.x() + 0.6 * x.y() - 0.61; }, &crossed, &end_error);
    EXPECT_GT(crossed, 30);
    EXPECT_LT(shift, 1e-12) << "jitter " << jitter;
    EXPECT_LT(end_error, 1e-14) << "jitter " << jitter;
  }
}

// A curved zero set: a crossing moves only where the two ends of its edge take their distance from different faces,
// whose linear phi have different gradients; the shift is a small fraction of the edge, second order on a regular
// grid and first order on a jittered one (measured at n = 40: 0.001 and 0.010 of the edge).
TEST(FastMarching, ReinitialisationOfACircleMovesCrossingsByLittle) {
  for (double jitter : {0.0, 0.3}) {
    const double shift =
        reinitialised_crossing_shift(40, jitter, [](const Vec3& x) { return (x - Vec3(0.5, 0.5, 0)).norm() - 0.3; });
    EXPECT_LT(shift, jitter > 0 ? 0.02 : 0.002) << "jitter " << jitter;  // fraction of the edge
  }
}

TEST(FastMarching, ZeroVerticesAndFacesAwayFromTheSetAreHandled) {
  const auto mesh = test_meshes::grid(8, 8);
  const auto t = build_topology(mesh.V, mesh.F);
  Vector phi(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) phi[v] = mesh.V(v, 0) - 0.5;  // the zero line runs along grid vertices
  const Vector d = distance_to_zero_set(mesh.V, mesh.F, t, phi);
  for (int v = 0; v < t.num_vertices; ++v) EXPECT_NEAR(d[v], std::abs(phi[v]), 1e-14) << "vertex " << v;
  EXPECT_THROW(distance_to_zero_set(mesh.V, mesh.F, t, Vector::Zero(3)), std::invalid_argument);
}

// Sheared and squashed grids are full of obtuse triangles (largest angles 153 and 169 degrees): the march must
// neither undershoot the true (Euclidean) distance nor produce NaN. With 153-degree angles the unfolding keeps it
// convergent; at 169 degrees some directions are overestimated by up to 30% (a known limitation).
TEST(FastMarching, ObtuseTrianglesDoNotUndershoot) {
  for (auto [shear, squash] : {std::pair{1.0, 0.5}, std::pair{1.5, 0.3}}) {
    double previous = INFINITY;
    for (int n : {20, 40, 80}) {
      auto mesh = test_meshes::grid(n, n);
      for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
        mesh.V(v, 0) += shear * mesh.V(v, 1);
        mesh.V(v, 1) *= squash;
      }
      const auto t = build_topology(mesh.V, mesh.F);
      for (int s : {0, center_vertex(n)}) {
        const Vector d = fast_marching(mesh.V, mesh.F, t, {{s, 0.0}});
        double mean = 0;  // mean relative error
        for (int v = 0; v < t.num_vertices; ++v) {
          ASSERT_FALSE(std::isnan(d[v]));
          const double exact = (mesh.V.row(v) - mesh.V.row(s)).norm();
          EXPECT_GT(d[v], exact - 1e-12) << "vertex " << v;
          if (v != s) mean += (d[v] - exact) / exact / (t.num_vertices - 1);
        }
        if (squash == 0.5 && s != 0) {
          EXPECT_LT(mean, 0.025) << "n " << n;  // measured 0.022, 0.015, 0.010
          EXPECT_LT(mean, 0.8 * previous) << "n " << n;
          previous = mean;
        }
      }
    }
  }
}

// The narrow-band reinitialisation passes the march one seed per (face, corner), unsorted and with repeats, and
// relies on the march keeping the smallest: it must match marching from zero_set_seeds' sorted, unique seeds, bit for
// bit, on a band (active mask) around the crossed faces, and leave the workspace reusable.
TEST(FastMarching, NarrowBandReinitialisationMatchesMarchingFromZeroSetSeeds) {
  const int n = 40;
  auto mesh = test_meshes::grid(n, n);
  test_meshes::jitter_grid(mesh, n, n, 0.3, 9);
  const auto t = build_topology(mesh.V, mesh.F);
  Vector phi(t.num_vertices);
  for (int v = 0; v < t.num_vertices; ++v) phi[v] = (Vec3(mesh.V.row(v)) - Vec3(0.5, 0.5, 0)).norm() - 0.3;
  std::vector<int> crossed, corners;
  for (int f = 0; f < t.num_faces; ++f) {
    const double lo = std::min({phi[mesh.F(f, 0)], phi[mesh.F(f, 1)], phi[mesh.F(f, 2)]});
    const double hi = std::max({phi[mesh.F(f, 0)], phi[mesh.F(f, 1)], phi[mesh.F(f, 2)]});
    if (lo >= 0 || hi <= 0) continue;
    crossed.push_back(f);
    for (int k = 0; k < 3; ++k) corners.push_back(mesh.F(f, k));
  }
  std::vector<char> active(t.num_vertices, 0);
  for (int v : k_ring(t, corners, 8)) active[v] = 1;
  const Vector expected =
      fast_marching(mesh.V, mesh.F, t, zero_set_seeds(mesh.V, mesh.F, phi, &crossed), INFINITY, &active);
  Vector d = Vector::Constant(t.num_vertices, INFINITY);
  std::vector<int> touched;
  FastMarchingWorkspace workspace;
  for (int round = 0; round < 2; ++round) {
    distance_to_zero_set(mesh.V, mesh.F, t, phi, &crossed, INFINITY, &active, d, touched, workspace);
    int reached = 0;
    for (int v = 0; v < t.num_vertices; ++v) {
      EXPECT_EQ(d[v], expected[v]) << "vertex " << v;
      reached += std::isfinite(expected[v]);
      if (!active[v]) EXPECT_EQ(d[v], INFINITY) << "vertex " << v;
    }
    EXPECT_EQ(static_cast<int>(touched.size()), reached);
    EXPECT_GT(reached, static_cast<int>(corners.size()) / 3);
    for (int v : touched) d[v] = INFINITY;
  }
}
