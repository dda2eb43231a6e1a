// cut_mesh end to end: a conforming cut mesh, parts bounded by the curves, the level set's areas, snapping,
// interpolation and error messages (its building blocks alone: test_cut_parts_and_faces.cpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "segrefine/cut.h"
#include "segrefine/mesh_topology.h"
#include "test_meshes.h"

using namespace segrefine;

namespace {

using Phase = std::function<double(const Vec3&)>;

// Vertex labels (the phase of least value) and the zero level set of phases given as functions of position.
struct LevelSetCase {
  IntVector vertex_labels;
  std::vector<Vector> phi;  // phi[label](vertex)
  ZeroLevelSet curves;
};

LevelSetCase level_set(const test_meshes::Mesh& mesh, const std::vector<Phase>& phases) {
  const MeshTopology t = build_topology(mesh.V, mesh.F);
  LevelSetCase c;
  c.vertex_labels.resize(t.num_vertices);
  c.phi.assign(phases.size(), Vector(t.num_vertices));
  for (int v = 0; v < t.num_vertices; ++v) {
    for (size_t k = 0; k < phases.size(); ++k) c.phi[k][v] = phases[k](mesh.V.row(v));
    int best = 0;
    for (size_t k = 1; k < phases.size(); ++k)
      if (c.phi[k][v] < c.phi[best][v]) best = static_cast<int>(k);
    c.vertex_labels[v] = best;
  }
  c.curves =
      extract_zero_level_set(mesh.V, mesh.F, t, c.vertex_labels, [&](int v, int label) { return c.phi[label][v]; });
  return c;
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * (b - a).cross(c - a).norm(); }

double mesh_area(const Vertices& V, const Faces& F) {
  double area = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) area += triangle_area(V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2)));
  return area;
}

// The area of each label in the piecewise-linear level set, computed without the cut: in every face, the part of the
// triangle where the label's interpolated phi is below that of the face's other corner labels (Sutherland-Hodgman
// clipping in barycentric coordinates).
std::map<int, double> level_set_areas(const test_meshes::Mesh& mesh, const LevelSetCase& c) {
  std::map<int, double> areas;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    std::set<int> labels;
    for (int k = 0; k < 3; ++k) labels.insert(c.vertex_labels[mesh.F(f, k)]);
    const Vec3 corner[3] = {mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)), mesh.V.row(mesh.F(f, 2))};
    for (int a : labels) {
      std::vector<Vec3> polygon = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};  // barycentric
      for (int b : labels) {
        if (b == a) continue;
        Vec3 g;  // phi_a - phi_b at the corners: keep g <= 0
        for (int k = 0; k < 3; ++k) g[k] = c.phi[a][mesh.F(f, k)] - c.phi[b][mesh.F(f, k)];
        std::vector<Vec3> clipped;
        for (size_t i = 0; i < polygon.size(); ++i) {
          const Vec3 &p = polygon[i], &q = polygon[(i + 1) % polygon.size()];
          const double gp = g.dot(p), gq = g.dot(q);
          if (gp <= 0) clipped.push_back(p);
          if ((gp < 0) != (gq < 0) && gp != gq) clipped.push_back(p + gp / (gp - gq) * (q - p));
        }
        polygon = clipped;
      }
      for (size_t i = 1; i + 1 < polygon.size(); ++i) {
        auto at = [&](const Vec3& l) { return Vec3(l[0] * corner[0] + l[1] * corner[1] + l[2] * corner[2]); };
        areas[a] += triangle_area(at(polygon[0]), at(polygon[i]), at(polygon[i + 1]));
      }
    }
  }
  return areas;
}

using Edge = std::pair<int, int>;
Edge edge_key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

// Edges of F used by one face only.
std::set<Edge> boundary_edges(const Faces& F) {
  std::map<Edge, int> count;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++count[edge_key(F(f, k), F(f, (k + 1) % 3))];
  std::set<Edge> out;
  for (const auto& [e, n] : count)
    if (n == 1) out.insert(e);
  return out;
}

// Number of closed loops formed by a set of edges in which every vertex has degree 2.
int count_loops(const std::set<Edge>& edges) {
  std::map<int, std::vector<int>> adjacent;
  for (const auto& [a, b] : edges) adjacent[a].push_back(b), adjacent[b].push_back(a);
  std::set<int> seen;
  int loops = 0;
  for (const auto& [start, next] : adjacent) {
    EXPECT_EQ(next.size(), 2u) << "vertex " << start << " is not on a simple loop";
    if (seen.count(start)) continue;
    ++loops;
    std::vector<int> stack = {start};
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      if (!seen.insert(v).second) continue;
      for (int w : adjacent[v]) stack.push_back(w);
    }
  }
  return loops;
}

struct PartShape {
  int euler = 0;           // V - E + F
  int boundary_loops = 0;  // of its boundary edges
};

// The part as a mesh of its own: manifold (build_topology's checks), its Euler characteristic and boundary loops.
// Its boundary edges (in cut-mesh ids) are the curve edges and mesh-boundary edges it touches: the part's boundary is
// exactly the curves plus the input's boundary.
PartShape check_part(const CutResult& cut, int label, const std::set<Edge>& cut_boundary) {
  const MeshPart part = extract_part(cut.V, cut.F, cut.face_labels, label);
  const MeshTopology t = build_topology(part.V, part.F);
  std::set<Edge> curve_edges;
  for (Eigen::Index k = 0; k < cut.curve_edges.rows(); ++k)
    curve_edges.insert({cut.curve_edges(k, 0), cut.curve_edges(k, 1)});
  std::set<Edge> part_boundary;
  for (const auto& [a, b] : boundary_edges(part.F)) {
    const Edge e = edge_key(part.vertices[a], part.vertices[b]);
    part_boundary.insert(e);
    EXPECT_TRUE(curve_edges.count(e) || cut_boundary.count(e)) << "boundary edge off the curves, label " << label;
  }
  // Every curve edge next to a face of this label bounds the part.
  for (Eigen::Index f = 0; f < cut.F.rows(); ++f) {
    if (cut.face_labels[f] != label) continue;
    for (int k = 0; k < 3; ++k) {
      const Edge e = edge_key(cut.F(f, k), cut.F(f, (k + 1) % 3));
      if (curve_edges.count(e)) EXPECT_TRUE(part_boundary.count(e)) << "curve edge inside part " << label;
    }
  }
  PartShape shape;
  shape.euler = static_cast<int>(part.V.rows() - t.edges.rows() + part.F.rows());
  shape.boundary_loops = count_loops(boundary_edges(part.F));
  return shape;
}

// Every curve point is a vertex of the cut mesh at the same position (within 1e-12 of the point, which snapping may
// move by at most `moved`), and every curve edge joins the new vertices of two consecutive points: the parts'
// boundaries are the curves (a polyline through the same points).
void expect_curves_are_edges(const CutResult& cut, const ZeroLevelSet& curves, double moved = 1e-12) {
  for (const auto& curve : curves.curves)
    for (const auto& p : curve.points) {
      double nearest = INFINITY;
      for (Eigen::Index k = 0; k < cut.curve_edges.rows(); ++k)
        for (int j = 0; j < 2; ++j)
          nearest = std::min(nearest, (Vec3(cut.V.row(cut.curve_edges(k, j))) - p.xyz).norm());
      EXPECT_LE(nearest, moved);
    }
  // And no curve edge is longer than the longest piece between consecutive points (nothing was joined across).
  double longest = 0;
  for (const auto& curve : curves.curves)
    for (size_t i = 0; i + 1 < curve.points.size() + (curve.closed ? 1 : 0); ++i)
      longest = std::max(longest, (curve.points[(i + 1) % curve.points.size()].xyz - curve.points[i].xyz).norm());
  for (Eigen::Index k = 0; k < cut.curve_edges.rows(); ++k)
    EXPECT_LE((cut.V.row(cut.curve_edges(k, 0)) - cut.V.row(cut.curve_edges(k, 1))).norm(), longest + 2 * moved);
}

// Smallest face area of the cut relative to its parent's.
double smallest_relative_area(const CutResult& cut, const test_meshes::Mesh& mesh) {
  double smallest = INFINITY;
  for (Eigen::Index f = 0; f < cut.F.rows(); ++f) {
    const int p = cut.face_parents[f];
    smallest = std::min(
        smallest, triangle_area(cut.V.row(cut.F(f, 0)), cut.V.row(cut.F(f, 1)), cut.V.row(cut.F(f, 2))) /
                      triangle_area(mesh.V.row(mesh.F(p, 0)), mesh.V.row(mesh.F(p, 1)), mesh.V.row(mesh.F(p, 2))));
  }
  return smallest;
}

void expect_areas(const CutResult& cut, const test_meshes::Mesh& mesh, const std::map<int, double>& reference,
                  double relative) {
  const double total = mesh_area(mesh.V, mesh.F);
  double sum = 0;
  for (const auto& [label, area] : reference) {
    const MeshPart part_mesh = extract_part(cut.V, cut.F, cut.face_labels, label);
    const double part = mesh_area(part_mesh.V, part_mesh.F);
    sum += part;
    EXPECT_NEAR(part, area, relative * area) << "label " << label;
  }
  EXPECT_NEAR(sum, total, 1e-12 * total);
  EXPECT_NEAR(mesh_area(cut.V, cut.F), total, 1e-12 * total);
}

std::vector<Curve> curves_of(const ZeroLevelSet& z) { return z.curves; }

// Axis-aligned grid of [0,1]^2 (test_meshes::grid): the face holding a point, or the edge it lies on.
CurvePoint locate(const test_meshes::Mesh& mesh, const MeshTopology& t, const Vec3& p) {
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Vec3 a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double area = (b - a).cross(c - a).z();
    const Vec3 l((b - p).cross(c - p).z() / area, (c - p).cross(a - p).z() / area, (a - p).cross(b - p).z() / area);
    if (l.minCoeff() <= 0) continue;
    CurvePoint out;
    out.face = static_cast<int>(f);
    out.barycentric = l;
    out.xyz = p;
    return out;
  }
  ADD_FAILURE() << "point outside the grid's faces";
  return {};
}

// A closed polygon in the plane of a grid as a curve through the mesh: its corners (inside faces) and every crossing
// of an edge, in order.
Curve embed_polygon(const test_meshes::Mesh& mesh, const std::vector<Vec3>& corners, int label_inside) {
  const MeshTopology t = build_topology(mesh.V, mesh.F);
  Curve curve;
  curve.closed = true;
  curve.label_a = 0, curve.label_b = label_inside;
  for (size_t i = 0; i < corners.size(); ++i) {
    const Vec3 p = corners[i], q = corners[(i + 1) % corners.size()];
    curve.points.push_back(locate(mesh, t, p));
    std::vector<std::pair<double, CurvePoint>> crossings;
    for (Eigen::Index e = 0; e < t.edges.rows(); ++e) {
      const Vec3 a = mesh.V.row(t.edges(e, 0)), b = mesh.V.row(t.edges(e, 1));
      const double denominator = (q - p).cross(b - a).z();
      if (denominator == 0) continue;
      const double s = (a - p).cross(b - a).z() / denominator, u = (a - p).cross(q - p).z() / denominator;
      if (s <= 0 || s >= 1 || u <= 0 || u >= 1) continue;
      CurvePoint x;
      x.edge = static_cast<int>(e);
      x.edge_t = u;
      x.face = t.edge_faces(e, 0);
      x.xyz = (1 - u) * a + u * b;
      crossings.push_back({s, x});
    }
    std::sort(crossings.begin(), crossings.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& c : crossings) curve.points.push_back(c.second);
  }
  return curve;
}

bool inside_polygon(const std::vector<Vec3>& polygon, const Vec3& p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
    if ((polygon[i].y() > p.y()) != (polygon[j].y() > p.y()) &&
        p.x() < (polygon[j].x() - polygon[i].x()) * (p.y() - polygon[i].y()) / (polygon[j].y() - polygon[i].y()) +
                    polygon[i].x())
      inside = !inside;
  return inside;
}

}  // namespace

TEST(Cut, SphereCutByOneLoopGivesTwoDiscs) {
  const auto mesh = test_meshes::icosphere(3);
  const auto c = level_set(mesh, {[](const Vec3& p) { return p.z() + 0.1 * p.x() - 0.31; },
                                  [](const Vec3& p) { return 0.31 - p.z() - 0.1 * p.x(); }});
  ASSERT_EQ(c.curves.curves.size(), 1u);
  ASSERT_TRUE(c.curves.curves[0].closed);
  const CutResult cut = cut_mesh(mesh.V, mesh.F, curves_of(c.curves), c.vertex_labels);

  // Conforming: the cut mesh is a valid closed manifold (a T-junction would leave boundary edges), a sphere.
  const MeshTopology t = build_topology(cut.V, cut.F);
  EXPECT_TRUE(boundary_edges(cut.F).empty());
  EXPECT_EQ(cut.V.rows() - t.edges.rows() + cut.F.rows(), 2);
  EXPECT_EQ(cut.V.rows(), mesh.V.rows() + static_cast<Eigen::Index>(c.curves.curves[0].points.size()));
  EXPECT_EQ(cut.curve_edges.rows(), static_cast<Eigen::Index>(c.curves.curves[0].points.size()));

  expect_areas(cut, mesh, level_set_areas(mesh, c), 1e-9);
  expect_curves_are_edges(cut, c.curves);
  for (int label : {0, 1}) {
    const PartShape shape = check_part(cut, label, {});
    EXPECT_EQ(shape.euler, 1) << "label " << label << " is not a disc";
    EXPECT_EQ(shape.boundary_loops, 1);
  }
  // Labels follow the level set: each face's centroid lies on its label's side.
  for (Eigen::Index f = 0; f < cut.F.rows(); ++f) {
    const Vec3 centroid = (cut.V.row(cut.F(f, 0)) + cut.V.row(cut.F(f, 1)) + cut.V.row(cut.F(f, 2))) / 3;
    EXPECT_EQ(cut.face_labels[f], centroid.z() + 0.1 * centroid.x() < 0.31 ? 0 : 1);
  }
  EXPECT_GT(smallest_relative_area(cut, mesh), 1e-6);
  EXPECT_EQ(cut.snapped_points, 0);
}

TEST(Cut, ThreeSegmentsMeetInsideAFaceAndEndOnTheMeshBoundary) {
  // Three 120-degree sectors around a point inside a face of the grid; linear phases make straight boundaries.
  const auto mesh = test_meshes::grid(10, 10);
  const Vec3 centre(0.437, 0.561, 0);
  std::vector<Phase> phases;
  for (int k = 0; k < 3; ++k) {
    const double angle = 0.3 + 2 * M_PI * k / 3;
    phases.push_back([=](const Vec3& p) { return -(p - centre).dot(Vec3(std::cos(angle), std::sin(angle), 0)); });
  }
  const auto c = level_set(mesh, phases);
  ASSERT_EQ(c.curves.junctions.size(), 1u);
  ASSERT_EQ(c.curves.curves.size(), 3u);
  const CutResult cut = cut_mesh(mesh.V, mesh.F, curves_of(c.curves), c.vertex_labels);

  // The junction is one new vertex inside its face, on three curve edges.
  int junction = -1;
  for (Eigen::Index v = 0; v < cut.V.rows(); ++v)
    if (cut.origin_kind[v] == VertexOrigin::Face) junction = static_cast<int>(v);
  ASSERT_GE(junction, 0);
  EXPECT_LT((Vec3(cut.V.row(junction)) - centre).norm(), 1e-12);
  EXPECT_EQ(cut.origin_index[junction], c.curves.junctions[0].face);
  EXPECT_EQ(((cut.curve_edges.array() == junction).rowwise().any()).count(), 3);

  expect_areas(cut, mesh, level_set_areas(mesh, c), 1e-9);
  expect_curves_are_edges(cut, c.curves);
  const std::set<Edge> square = boundary_edges(cut.F);
  for (int label : {0, 1, 2}) {
    const PartShape shape = check_part(cut, label, square);
    EXPECT_EQ(shape.euler, 1) << "label " << label;
    EXPECT_EQ(shape.boundary_loops, 1);  // two curve arms and a stretch of the square's boundary
  }
  // The sectors' areas are also known analytically: within each, the label is that of the sector.
  for (Eigen::Index f = 0; f < cut.F.rows(); ++f) {
    const Vec3 centroid = (cut.V.row(cut.F(f, 0)) + cut.V.row(cut.F(f, 1)) + cut.V.row(cut.F(f, 2))) / 3;
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (phases[k](centroid) < phases[best](centroid)) best = k;
    EXPECT_EQ(cut.face_labels[f], best);
  }
  EXPECT_GT(smallest_relative_area(cut, mesh), 1e-6);
}

TEST(Cut, CurvePassingWithin1e9OfAVertexIsSnappedToIt) {
  // A straight boundary through (0.5 + 1e-9, 0.5): the grid vertex at (0.5, 0.5) is 1e-9 from it.
  const auto mesh = test_meshes::grid(10, 10);
  const Vec3 normal(std::cos(0.3), std::sin(0.3), 0), through(0.5 + 1e-9, 0.5, 0);
  const auto c = level_set(mesh, {[&](const Vec3& p) { return (p - through).dot(normal); },
                                  [&](const Vec3& p) { return -(p - through).dot(normal); }});
  int vertex = -1;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if ((Vec3(mesh.V.row(v)) - Vec3(0.5, 0.5, 0)).norm() < 1e-12) vertex = static_cast<int>(v);
  ASSERT_GE(vertex, 0);

  const CutResult cut = cut_mesh(mesh.V, mesh.F, curves_of(c.curves), c.vertex_labels);
  EXPECT_GE(cut.snapped_points, 1);
  EXPECT_TRUE(((cut.curve_edges.array() == vertex).rowwise().any()).any()) << "the curve goes through the vertex";
  EXPECT_GT(smallest_relative_area(cut, mesh), 1e-6);
  expect_areas(cut, mesh, level_set_areas(mesh, c), 1e-9);
  expect_curves_are_edges(cut, c.curves, 1e-6 * 0.15);  // moved by at most tolerance x edge length
  const std::set<Edge> square = boundary_edges(cut.F);
  for (int label : {0, 1}) EXPECT_EQ(check_part(cut, label, square).euler, 1);
}

TEST(Cut, CurveCrossingAFaceTwice) {
  // A thin closed strip 0.05 wide whose two long sides both cross the faces between x = 0.25 and 0.5; no grid vertex
  // lies inside it, so its label comes from across the curve.
  const auto mesh = test_meshes::grid(4, 4);
  const std::vector<Vec3> strip = {{0.40, 0.10, 0}, {0.45, 0.10, 0}, {0.45, 0.88, 0}, {0.40, 0.88, 0}};
  const Curve curve = embed_polygon(mesh, strip, 1);
  IntVector labels(mesh.V.rows());
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) labels[v] = inside_polygon(strip, mesh.V.row(v)) ? 1 : 0;
  ASSERT_EQ(labels.sum(), 0);

  // Some face is crossed by two pieces of the curve that do not meet.
  const MeshTopology t = build_topology(mesh.V, mesh.F);
  std::map<int, int> crossings_per_face;
  for (const auto& p : curve.points)
    if (p.edge >= 0)
      for (int side = 0; side < 2; ++side) ++crossings_per_face[t.edge_faces(p.edge, side)];
  EXPECT_TRUE(
      std::any_of(crossings_per_face.begin(), crossings_per_face.end(), [](const auto& x) { return x.second == 4; }));

  const CutResult cut = cut_mesh(mesh.V, mesh.F, {curve}, labels);
  const double strip_area = 0.05 * 0.78;
  expect_areas(cut, mesh, {{0, 1 - strip_area}, {1, strip_area}}, 1e-12);
  ZeroLevelSet as_set;
  as_set.curves = {curve};
  expect_curves_are_edges(cut, as_set);
  const std::set<Edge> square = boundary_edges(cut.F);
  EXPECT_EQ(square.size(), 16u);
  const PartShape inner = check_part(cut, 1, square), outer = check_part(cut, 0, square);
  EXPECT_EQ(inner.euler, 1);
  EXPECT_EQ(outer.euler, 0);  // an annulus: the square's boundary and the strip's
  EXPECT_EQ(outer.boundary_loops, 2);
}

TEST(Cut, AStripThinnerThanTheToleranceVanishes) {
  // The strip of CurveCrossingAFaceTwice 1e-9 wide: its two sides' points on each edge (4e-9 apart in t) and its
  // corners merge, the two sides become one path ending inside the mesh, and that slit is dropped: nothing is cut.
  const auto mesh = test_meshes::grid(4, 4);
  const std::vector<Vec3> strip = {{0.40, 0.10, 0}, {0.40 + 1e-9, 0.10, 0}, {0.40 + 1e-9, 0.88, 0}, {0.40, 0.88, 0}};
  const CutResult cut = cut_mesh(mesh.V, mesh.F, {embed_polygon(mesh, strip, 1)}, IntVector::Zero(mesh.V.rows()));
  EXPECT_GT(cut.snapped_points, 0);
  EXPECT_EQ(cut.V.rows(), mesh.V.rows());
  EXPECT_TRUE(cut.F == mesh.F);
  EXPECT_TRUE((cut.face_labels.array() == 0).all());
  EXPECT_EQ(cut.curve_edges.rows(), 0);
}

TEST(Cut, LinearFieldsAreReproducedAndCornerSeamsStaySplit) {
  const auto mesh = test_meshes::icosphere(2);
  const auto c = level_set(mesh, {[](const Vec3& p) { return p.x() - 0.2 * p.y() - 0.1; },
                                  [](const Vec3& p) { return 0.1 - p.x() + 0.2 * p.y(); }});
  const CutResult cut = cut_mesh(mesh.V, mesh.F, curves_of(c.curves), c.vertex_labels);
  auto field = [](const Vec3& p) { return Eigen::Vector2d(2 * p.x() - 3 * p.y() + p.z(), p.y() - 0.5 * p.z()); };
  Eigen::MatrixXd values(mesh.V.rows(), 2);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) values.row(v) = field(mesh.V.row(v)).transpose();
  const Eigen::MatrixXd on_cut = interpolate_vertex_values(cut, values);
  const Eigen::MatrixXd positions = interpolate_vertex_values(cut, Eigen::MatrixXd(mesh.V));
  ASSERT_EQ(on_cut.rows(), cut.V.rows());
  for (Eigen::Index v = 0; v < cut.V.rows(); ++v) {
    EXPECT_LT((on_cut.row(v).transpose() - field(cut.V.row(v))).norm(), 1e-14);
    EXPECT_EQ((positions.row(v) - cut.V.row(v)).norm(), 0.0);
  }
  // Per-corner "UVs": (x, y) plus an offset that jumps between faces with x of the centroid above or below 0: a seam.
  // On the cut, every corner keeps its parent face's offset.
  auto offset = [&](Eigen::Index f) {
    return Vec3(mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))).x() > 0 ? 10.0 : 0.0;
  };
  Eigen::MatrixXd uv(3 * mesh.F.rows(), 2);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) uv.row(3 * f + k) << mesh.V(mesh.F(f, k), 0) + offset(f), mesh.V(mesh.F(f, k), 1);
  const Eigen::MatrixXd cut_uv = interpolate_corner_values(cut, uv);
  for (Eigen::Index f = 0; f < cut.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(cut_uv(3 * f + k, 0), cut.V(cut.F(f, k), 0) + offset(cut.face_parents[f]), 1e-13);
      EXPECT_NEAR(cut_uv(3 * f + k, 1), cut.V(cut.F(f, k), 1), 1e-13);
    }
}

TEST(Cut, BadInputSaysWhatIsWrong) {
  const auto mesh = test_meshes::grid(4, 4);
  const auto c =
      level_set(mesh, {[](const Vec3& p) { return p.x() - 0.37; }, [](const Vec3& p) { return 0.37 - p.x(); }});
  auto expect_message = [&](const std::vector<Curve>& curves, const IntVector& labels, const std::string& fragment) {
    try {
      cut_mesh(mesh.V, mesh.F, curves, labels);
      ADD_FAILURE() << "no exception, expected '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  // Labels the curves do not separate.
  IntVector wrong = c.vertex_labels;
  wrong[0] = 1 - wrong[0];
  expect_message(curves_of(c.curves), wrong, "do not separate the labels");
  expect_message(curves_of(c.curves), IntVector::Zero(3), "vertex_labels has 3 entries");
  // A point on an edge that does not exist, and consecutive points with no common face.
  auto bad = curves_of(c.curves);
  bad[0].points[0].edge = 100000;
  expect_message(bad, c.vertex_labels, "out of range");
  bad = curves_of(c.curves);
  std::swap(bad[0].points[1], bad[0].points.back());
  expect_message(bad, c.vertex_labels, "lie on no common face");
  // Two curves crossing inside a face: the x = 0.37 line and a y = 0.33 line.
  const auto d =
      level_set(mesh, {[](const Vec3& p) { return p.y() - 0.33; }, [](const Vec3& p) { return 0.33 - p.y(); }});
  std::vector<Curve> crossing = curves_of(c.curves);
  crossing.push_back(d.curves.curves[0]);
  expect_message(crossing, c.vertex_labels, "cross");
}
