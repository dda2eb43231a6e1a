// Colour indicators for texture / vertex-colour segmentation (Section 7.1, numerical note 10).
#pragma once

#include "segrefine/operators.h"

namespace segrefine {

// colours  #V by 3 (or #F*3 by 3 for corners, row 3f+k = corner k of face f), sRGB in [0, 1]
using Colours = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

enum class ColourMeasure {
  Hue,  // the paper's: polar angle in the a-b plane of CIE Lab, as the chroma-weighted unit vector (no wrap-around)
  Lab,  // the full CIE Lab colour gradient
};

// sRGB (0-1, gamma-encoded) to CIE Lab (D65 white), rows are colours.
Colours srgb_to_lab(const Colours& srgb);
// Blender's scene-linear RGB to gamma-encoded sRGB (the IEC 61966-2-1 transfer curve), rows are colours.
Colours linear_to_srgb(const Colours& linear);

// Per-corner colours averaged to vertices with the corner's face area as weight (the face's share of the vertex);
// a vertex whose faces all have zero area takes the plain mean of its corners, a vertex of no face (0, 0, 0).
// Checks what it reads before reading it (it may run before the mesh is validated) and throws
// std::invalid_argument for corner colours that are not 3 #F rows in [0, 1], a face index outside
// [0, num_vertices), num_vertices above #V, or a non-finite coordinate of a vertex that a face uses.
Colours corner_to_vertex_colours(const Faces& F, const Vertices& V, const Colours& corner_colours, int num_vertices);

struct ColourOptions {
  ColourMeasure measure = ColourMeasure::Hue;
  double gamma = 0.0;  // Eq. 5 scale for |grad I|; 0 = automatic
  double exponent = 2.0;
  // Hue vectors are (a, b) / sqrt(a^2 + b^2 + chroma_floor^2): unit for saturated colours, fading to zero for grey,
  // which has no hue (numerical note 10).
  double chroma_floor = 5.0;
};

// g = 1 / (1 + (|grad I| / gamma)^n), |grad I| the Frobenius norm of the surface gradient (our W_grad) of the
// feature channels. Automatic gamma: a fifth of the median of |grad I| over the vertices where it exceeds 1% of its
// maximum (colour edges are thin, so a percentile over all vertices would see none), or g = 1 everywhere when the
// colour changes by less than 1e-3 per edge anywhere (uniform colour, or grey under the hue measure); it scales with 1
// / mesh size as the gradient does, so a rescaled mesh gives the same g.
Vector colour_indicator(const Vertices& V, const DifferentialOperators& ops, const Colours& vertex_colours,
                        const ColourOptions& options, double* gamma_used = nullptr);

// Throws std::invalid_argument naming the first bad row: wrong count, NaN, or a value outside [0, 1].
void check_colours(const Colours& colours, Eigen::Index expected_rows, const char* what);

}  // namespace segrefine
