// Triangulation of one mesh face subdivided by curve pieces (the inner step of cut.h): the face, its sides split at
// the curve points on them, and the curve segments inside it, as a planar straight-line graph in the face's plane.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace segrefine {

// A triangle subdivided by constraint segments.
//   points       2D positions of every point (corners, points on the sides, points inside)
//   sides        per point, a bit mask of the triangle's sides it lies on: bit k for side k (corner k -> corner
//                k + 1); a corner has two bits, a point on a side one, a point inside none. Three points sharing a
//                bit are collinear, whatever rounding says, and never make a triangle.
//   boundary     the ring of points around the triangle, counter-clockwise: corner 0, side 0's points, corner 1, ...
//   constraints  segments (point ids) inside the triangle: chords between points of different sides, or paths and
//                junctions through inner points. No duplicates, none along a side.
struct SubdividedTriangle {
  std::vector<Eigen::Vector2d> points;
  std::vector<int> sides;
  std::vector<int> boundary;
  std::vector<std::array<int, 2>> constraints;
};

// Triangles (point ids, counter-clockwise) covering the triangle, with every constraint an edge of the result and
// every point a vertex of it (no Steiner points). The regions between constraints are traced as the faces of the
// planar graph (boundary ring plus constraints, each point's edges in angular order) and each is ear-clipped,
// taking at every step the ear of best shape (4 sqrt(3) area / sum of squared edge lengths) among the strictly convex
// ears that hold no other point of the region (closed triangle) and whose corners do not share a side.
// Throws std::invalid_argument for constraints that cross away from a common point, a constraint or inner point not
// connected to the boundary, or a constraint that ends inside the triangle without continuing (a slit), and
// std::runtime_error if a region has no admissible ear (not expected for valid input).
std::vector<std::array<int, 3>> triangulate_subdivided_triangle(const SubdividedTriangle& triangle);

}  // namespace segrefine
