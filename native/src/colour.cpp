#include "segrefine/colour.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace segrefine {
namespace {

double srgb_decode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double srgb_encode(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }
double lab_f(double t) {
  const double d = 6.0 / 29;
  return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29;
}

}  // namespace

Colours linear_to_srgb(const Colours& linear) {
  Colours out(linear.rows(), 3);
  for (Eigen::Index i = 0; i < linear.rows(); ++i)
    for (int c = 0; c < 3; ++c) out(i, c) = srgb_encode(std::clamp(linear(i, c), 0.0, 1.0));
  return out;
}

Colours srgb_to_lab(const Colours& srgb) {
  Eigen::Matrix3d to_xyz;  // linear sRGB -> XYZ (D65)
  to_xyz << 0.4124564, 0.3575761, 0.1804375, 0.2126729, 0.7151522, 0.0721750, 0.0193339, 0.1191920, 0.9503041;
  const Vec3 white(0.95047, 1.0, 1.08883);
  Colours lab(srgb.rows(), 3);
  for (Eigen::Index i = 0; i < srgb.rows(); ++i) {
    const Vec3 linear(srgb_decode(srgb(i, 0)), srgb_decode(srgb(i, 1)), srgb_decode(srgb(i, 2)));
    const Vec3 xyz = (to_xyz * linear).cwiseQuotient(white);
    const double fx = lab_f(xyz(0)), fy = lab_f(xyz(1)), fz = lab_f(xyz(2));
    lab.row(i) << 116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz);
  }
  return lab;
}

Colours corner_to_vertex_colours(const Faces& F, const Vertices& V, const Colours& corner_colours, int num_vertices) {
  // Callers convert colours before the mesh is validated (build_topology): check what is read here first.
  if (num_vertices < 0 || num_vertices > V.rows())
    throw std::invalid_argument("corner colours: " + std::to_string(num_vertices) + " vertices asked for, V has " +
                                std::to_string(V.rows()));
  check_colours(corner_colours, 3 * F.rows(), "corner colours");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      if (v < 0 || v >= num_vertices)
        throw std::invalid_argument("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                    " (the mesh has " + std::to_string(num_vertices) + ")");
      if (!V.row(v).allFinite())
        throw std::invalid_argument("vertex " + std::to_string(v) + " has a non-finite coordinate");
    }
  Colours sum = Colours::Zero(num_vertices, 3), plain = Colours::Zero(num_vertices, 3);
  Vector weight = Vector::Zero(num_vertices), corners = Vector::Zero(num_vertices);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double area = (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) {
      sum.row(F(f, k)) += area * corner_colours.row(3 * f + k);
      weight(F(f, k)) += area;
      plain.row(F(f, k)) += corner_colours.row(3 * f + k);
      corners(F(f, k)) += 1;
    }
  }
  // Where every face around a vertex has zero area, its corners count alike; a vertex of no face stays black.
  for (int v = 0; v < num_vertices; ++v)
    if (weight(v) > 0)
      sum.row(v) /= weight(v);
    else if (corners(v) > 0)
      sum.row(v) = plain.row(v) / corners(v);
  return sum;
}

void check_colours(const Colours& colours, Eigen::Index expected_rows, const char* what) {
  if (colours.rows() != expected_rows) {
    std::ostringstream s;
    s << what << ": " << colours.rows() << " colours given, " << expected_rows << " expected";
    throw std::invalid_argument(s.str());
  }
  for (Eigen::Index i = 0; i < colours.rows(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!(colours(i, c) >= 0 && colours(i, c) <= 1)) {
        std::ostringstream s;
        s << what << "[" << i << "] = (" << colours(i, 0) << ", " << colours(i, 1) << ", " << colours(i, 2)
          << ") is not an RGB colour in [0, 1]";
        throw std::invalid_argument(s.str());
      }
}

Vector colour_indicator(const Vertices& V, const DifferentialOperators& ops, const Colours& vertex_colours,
                        const ColourOptions& options, double* gamma_used) {
  const int n = ops.topology.num_vertices;
  if (ops.gradient.rows() != 3 * n)
    throw std::logic_error("the colour criterion needs the gradient operator (OperatorOptions::gradient)");
  check_colours(vertex_colours, n, "vertex colours");
  if (!(options.gamma >= 0) || !std::isfinite(options.gamma))
    throw std::invalid_argument("colour gamma must be finite and non-negative (0 = automatic)");
  const Colours lab = srgb_to_lab(vertex_colours);
  Eigen::MatrixXd channels(n, options.measure == ColourMeasure::Hue ? 2 : 3);
  for (int v = 0; v < n; ++v) {
    if (options.measure == ColourMeasure::Hue) {
      const double a = lab(v, 1), b = lab(v, 2);
      const double scale = 1 / std::sqrt(a * a + b * b + options.chroma_floor * options.chroma_floor);
      channels.row(v) << a * scale, b * scale;
    } else {
      channels.row(v) = lab.row(v);
    }
  }
  Vector magnitude = Vector::Zero(n);
  for (Eigen::Index c = 0; c < channels.cols(); ++c) {
    const Vector grad = ops.gradient * channels.col(c);
    for (int v = 0; v < n; ++v) magnitude(v) += grad.segment<3>(3 * v).squaredNorm();
  }
  magnitude = magnitude.cwiseSqrt();
  double gamma = options.gamma;
  if (gamma == 0) {
    // Colour edges are thin: take the median over the vertices that see one (above 1% of the strongest).
    const double mean_edge = mean_edge_length(V, ops.topology);
    const double floor = 0.01 * magnitude.maxCoeff();
    std::vector<double> values;
    for (int v = 0; v < n; ++v)
      if (magnitude(v) > floor) values.push_back(magnitude(v));
    // Changes below 1e-3 (hue vector or Lab units) per edge are rounding, not colour edges.
    if (values.empty() || magnitude.maxCoeff() * mean_edge < 1e-3) {
      gamma = 1;  // a uniformly coloured mesh: g = 1 everywhere
    } else {
      std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
      gamma = 0.2 * values[values.size() / 2];
    }
  }
  if (gamma_used) *gamma_used = gamma;
  Vector g(n);
  for (int v = 0; v < n; ++v) g(v) = 1 / (1 + std::pow(magnitude(v) / gamma, options.exponent));
  return g;
}

}  // namespace segrefine
