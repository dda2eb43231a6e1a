// Princeton metrics on generated grids with hand-computed values (the benchmark-data check is
// tests/python/test_metrics_reference.py), plus the OBJ curve writer of mesh_io.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "segrefine/mesh_io.h"
#include "segrefine/metrics.h"
#include "test_meshes.h"

using segrefine::evaluate_segmentation;
using segrefine::IntVector;
using segrefine::SegmentationScores;

namespace {

constexpr int kNx = 10, kNy = 6;
constexpr double kTight = 1e-12;

// Labels of the grid(kNx, kNy) faces: 0 for quad columns left of `column`, 1 from it on.
IntVector split_at_column(int column) {
  IntVector labels(2 * kNx * kNy);
  for (int f = 0; f < labels.size(); ++f) labels(f) = (f / 2) % kNx < column ? 0 : 1;
  return labels;
}

// The avgRadius of the definition, from the face centroids (all faces of the grid have the same area).
double grid_average_radius(const test_meshes::Mesh& m) {
  segrefine::Vec3 c = segrefine::Vec3::Zero();
  std::vector<segrefine::Vec3> centroids;
  for (int f = 0; f < m.F.rows(); ++f)
    centroids.push_back((m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0);
  for (const auto& p : centroids) c += p / double(centroids.size());
  double radius = 0;
  for (const auto& p : centroids) radius += (p - c).norm() / double(centroids.size());
  return radius;
}

void expect_region_scores_equal(const SegmentationScores& x, const SegmentationScores& y) {
  EXPECT_NEAR(x.hd, y.hd, kTight);
  EXPECT_NEAR(x.rm, y.rm, kTight);
  EXPECT_NEAR(x.rf, y.rf, kTight);
  EXPECT_NEAR(x.ri, y.ri, kTight);
  EXPECT_NEAR(x.gce_f, y.gce_f, kTight);
  EXPECT_NEAR(x.lce_f, y.lce_f, kTight);
  EXPECT_NEAR(x.gce_a, y.gce_a, kTight);
  EXPECT_NEAR(x.lce_a, y.lce_a, kTight);
}

}  // namespace

TEST(Metrics, IdenticalSegmentationsScoreZero) {
  const auto m = test_meshes::grid(kNx, kNy);
  const IntVector labels = split_at_column(4);
  const SegmentationScores s = evaluate_segmentation(m.V, m.F, labels, labels);
  ASSERT_TRUE(s.cd_defined);
  EXPECT_EQ(s.cd, 0.0);
  expect_region_scores_equal(s, SegmentationScores{});
}

TEST(Metrics, RefinementOfOneSegment) {
  // A splits the grid in halves, B is one segment: A refines B, so the consistency errors vanish.
  const auto m = test_meshes::grid(kNx, kNy);
  const IntVector a = split_at_column(5), b = IntVector::Zero(2 * kNx * kNy);
  const SegmentationScores s = evaluate_segmentation(m.V, m.F, a, b);
  EXPECT_FALSE(s.cd_defined);
  EXPECT_TRUE(std::isnan(s.cd));
  EXPECT_NEAR(s.rm, 0.5, kTight);  // B's only segment overlaps its best A segment by half the area
  EXPECT_NEAR(s.rf, 0.0, kTight);
  EXPECT_NEAR(s.hd, 0.25, kTight);
  // D = (m/2)^2 pairs split by A only; 1 - RI = 2 D / (m - 1)^2.
  const double faces = 2 * kNx * kNy;
  EXPECT_NEAR(s.ri, 2 * (faces / 2) * (faces / 2) / ((faces - 1) * (faces - 1)), kTight);
  EXPECT_NEAR(s.gce_f, 0.0, kTight);
  EXPECT_NEAR(s.lce_f, 0.0, kTight);
  EXPECT_NEAR(s.gce_a, 0.0, kTight);
  EXPECT_NEAR(s.lce_a, 0.0, kTight);
}

TEST(Metrics, ShiftedSplitOfAGrid) {
  // A cuts at x = 0.4, B at x = 0.6: overlaps (by area fraction) A0&B0 = 0.4, A1&B0 = 0.2, A1&B1 = 0.4.
  const auto m = test_meshes::grid(kNx, kNy);
  const IntVector a = split_at_column(4), b = split_at_column(6);
  const SegmentationScores s = evaluate_segmentation(m.V, m.F, a, b);
  EXPECT_NEAR(s.rm, 0.2, kTight);
  EXPECT_NEAR(s.rf, 0.2, kTight);
  EXPECT_NEAR(s.hd, 0.2, kTight);
  // Per-face errors E(A,B) = 0, 2/3, 1/3 and E(B,A) = 1/3, 2/3, 0 on the three cells.
  EXPECT_NEAR(s.gce_f, 0.2 * 2 / 3 + 0.4 / 3, kTight);
  EXPECT_NEAR(s.lce_f, 0.2 * 2 / 3, kTight);
  EXPECT_NEAR(s.gce_a, s.gce_f, kTight);  // equal face areas
  EXPECT_NEAR(s.lce_a, s.lce_f, kTight);
  const double faces = 2 * kNx * kNy, n00 = 0.4 * faces, n10 = 0.2 * faces, n11 = 0.4 * faces;
  auto pairs = [](double k) { return k * (k - 1) / 2; };
  const double disagreeing = pairs(0.4 * faces) + pairs(0.6 * faces) + pairs(0.6 * faces) + pairs(0.4 * faces) -
                             2 * (pairs(n00) + pairs(n10) + pairs(n11));
  EXPECT_NEAR(s.ri, 2 * disagreeing / ((faces - 1) * (faces - 1)), kTight);
  // Cuts are the vertex columns x = 0.4 and x = 0.6, two horizontal edges apart along the mesh.
  ASSERT_TRUE(s.cd_defined);
  EXPECT_NEAR(s.cd, 0.2 / grid_average_radius(m), 1e-12);
}

TEST(Metrics, SymmetriesAndInvariances) {
  auto m = test_meshes::grid(kNx, kNy);
  test_meshes::jitter_grid(m, kNx, kNy, 0.3, 7);
  test_meshes::lift(m, [](double x, double y) { return 0.3 * std::sin(3 * x) * y; });
  IntVector a(m.F.rows()), b(m.F.rows());
  for (int f = 0; f < m.F.rows(); ++f) a(f) = (f * 7) % 13 < 5 ? 0 : ((f / 2) % kNx < 3 ? 1 : 2), b(f) = (f / 9) % 4;
  const SegmentationScores ab = evaluate_segmentation(m.V, m.F, a, b), ba = evaluate_segmentation(m.V, m.F, b, a);
  ASSERT_TRUE(ab.cd_defined);
  EXPECT_NEAR(ab.cd, ba.cd, kTight);
  EXPECT_NEAR(ab.rm, ba.rf, kTight);
  EXPECT_NEAR(ab.ri, ba.ri, kTight);
  EXPECT_NEAR(ab.gce_f, ba.gce_f, kTight);
  EXPECT_NEAR(ab.lce_a, ba.lce_a, kTight);

  // Label values are names only; rigid motions and uniform scaling change nothing.
  IntVector renamed = a;
  for (int f = 0; f < renamed.size(); ++f) renamed(f) = 1000 - 3 * a(f);
  const SegmentationScores r = evaluate_segmentation(m.V, m.F, renamed, b);
  EXPECT_NEAR(r.cd, ab.cd, kTight);
  expect_region_scores_equal(r, ab);
  segrefine::Vertices moved = 2.5 * m.V;
  moved.col(0).array() += 4.0;
  const SegmentationScores t = evaluate_segmentation(moved, m.F, a, b);
  EXPECT_NEAR(t.cd, ab.cd, 1e-12);
  expect_region_scores_equal(t, ab);
}

TEST(Metrics, UnlabelledIsOneMoreSegment) {
  const auto m = test_meshes::grid(kNx, kNy);
  const IntVector a = split_at_column(4), b = split_at_column(6);
  IntVector a_unlabelled = a;
  for (int f = 0; f < a.size(); ++f)
    if (a(f) == 1) a_unlabelled(f) = -1;
  const SegmentationScores s = evaluate_segmentation(m.V, m.F, a, b),
                           u = evaluate_segmentation(m.V, m.F, a_unlabelled, b);
  EXPECT_NEAR(u.cd, s.cd, kTight);
  expect_region_scores_equal(u, s);
}

TEST(Metrics, CutDiscrepancyUndefinedAcrossComponents) {
  // Two grids side by side without shared vertices; A cuts only the first, B only the second.
  const auto g = test_meshes::grid(4, 4);
  segrefine::Vertices V(2 * g.V.rows(), 3);
  segrefine::Faces F(2 * g.F.rows(), 3);
  V << g.V, g.V.rowwise() + Eigen::RowVector3d(2, 0, 0);
  F << g.F, g.F.array() + int(g.V.rows());
  IntVector a = IntVector::Zero(F.rows()), b = IntVector::Zero(F.rows());
  a.head(8).setOnes();
  b.tail(8).setOnes();
  const SegmentationScores s = evaluate_segmentation(V, F, a, b);
  EXPECT_FALSE(s.cd_defined);
  EXPECT_TRUE(std::isnan(s.cd));
  EXPECT_GT(s.hd, 0.0);
}

TEST(Metrics, RejectsBadInput) {
  const auto m = test_meshes::grid(2, 2);
  const IntVector good = IntVector::Zero(8);
  EXPECT_THROW(evaluate_segmentation(m.V, m.F, IntVector::Zero(7), good), std::invalid_argument);
  IntVector bad = good;
  bad(3) = -2;
  try {
    evaluate_segmentation(m.V, m.F, good, bad);
    FAIL() << "label -2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "face 3 has label -2 (labels are -1 or non-negative)");
  }
  segrefine::Faces broken = m.F;
  broken(5, 1) = 99;
  EXPECT_THROW(evaluate_segmentation(m.V, broken, good, good), std::invalid_argument);
}

TEST(MeshIo, CurvesAsObjPolylines) {
  segrefine::CurvePolyline open_curve, closed_curve;
  open_curve.points.resize(2, 3);
  open_curve.points << 0, 0, 0, 1, 0, 0;
  closed_curve.points.resize(3, 3);
  closed_curve.points << 0, 0, 1, 1, 0, 1, 0, 1, 1;
  closed_curve.closed = true;
  const std::string path = ::testing::TempDir() + "segrefine_curves.obj";
  segrefine::write_curves_obj(path, {open_curve, segrefine::CurvePolyline{}, closed_curve});
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "v 0 0 0\nv 1 0 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nl 1 2\nl 3 4 5 3\n");
  std::remove(path.c_str());
}
