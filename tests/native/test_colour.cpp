#include <gtest/gtest.h>

#include "segrefine/colour.h"
#include "test_meshes.h"

using namespace segrefine;

TEST(Colour, SrgbToLabReferenceValues) {
  Colours c(4, 3);
  c << 1, 1, 1, 1, 0, 0, 0, 0, 1, 0.5, 0.5, 0.5;
  const Colours lab = srgb_to_lab(c);
  // Reference values (D65): white (100, 0, 0); red (53.24, 80.09, 67.20); blue (32.30, 79.19, -107.86);
  // sRGB grey 0.5 (53.39, 0, 0). Tolerance 0.02 Lab units (rounding of the published constants).
  EXPECT_NEAR(lab(0, 0), 100.0, 0.02);
  EXPECT_NEAR(lab(0, 1), 0.0, 0.02);
  EXPECT_NEAR(lab(1, 0), 53.24, 0.02);
  EXPECT_NEAR(lab(1, 1), 80.09, 0.02);
  EXPECT_NEAR(lab(1, 2), 67.20, 0.02);
  EXPECT_NEAR(lab(2, 2), -107.86, 0.02);
  EXPECT_NEAR(lab(3, 0), 53.39, 0.02);
  EXPECT_NEAR(lab(3, 1), 0.0, 0.02);
}

TEST(Colour, SceneLinearToSrgb) {
  Colours linear(3, 3);
  linear << 0, 0, 0, 1, 1, 1, 0.214041, 0.0031308, 0.5;
  const Colours s = linear_to_srgb(linear);
  EXPECT_NEAR(s(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(s(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(s(2, 0), 0.5, 1e-5);      // linear 0.214 is sRGB 0.5
  EXPECT_NEAR(s(2, 1), 0.04045, 1e-5);  // the two branches meet
}

TEST(Colour, IndicatorIsLowOnlyAtTheColourEdge) {
  const auto m = test_meshes::grid(30, 30);
  const auto ops = build_operators(m.V, m.F);
  for (ColourMeasure measure : {ColourMeasure::Hue, ColourMeasure::Lab}) {
    Colours c(m.V.rows(), 3);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
      if (m.V(v, 0) < 0.5)
        c.row(v) << 0.9, 0.1, 0.1;
      else
        c.row(v) << 0.1, 0.2, 0.9;
    }
    ColourOptions options;
    options.measure = measure;
    const Vector g = colour_indicator(m.V, ops, c, options);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
      const double distance = std::abs(m.V(v, 0) - 0.5);
      if (distance > 0.1) EXPECT_NEAR(g(v), 1.0, 1e-12);
      if (distance < 0.02) EXPECT_LT(g(v), 0.1);
    }
  }
}

TEST(Colour, GreyHasNoHue) {
  const auto m = test_meshes::grid(20, 20);
  const auto ops = build_operators(m.V, m.F);
  Colours c(m.V.rows(), 3);
  // Dark grey to light grey: a strong lightness edge but no hue, so the hue measure ignores it.
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) c.row(v).setConstant(m.V(v, 0) < 0.5 ? 0.2 : 0.8);
  ColourOptions hue;
  EXPECT_GT(colour_indicator(m.V, ops, c, hue).minCoeff(), 0.99);
  ColourOptions lab;
  lab.measure = ColourMeasure::Lab;
  EXPECT_LT(colour_indicator(m.V, ops, c, lab).minCoeff(), 0.1);
}

TEST(Colour, BadColoursAreRejected) {
  const auto m = test_meshes::grid(2, 2);
  const auto ops = build_operators(m.V, m.F);
  Colours c = Colours::Constant(m.V.rows(), 3, 0.5);
  c(4, 1) = 1.5;
  EXPECT_THROW(colour_indicator(m.V, ops, c, {}), std::invalid_argument);
  c(4, 1) = std::nan("");
  EXPECT_THROW(colour_indicator(m.V, ops, c, {}), std::invalid_argument);
  EXPECT_THROW(colour_indicator(m.V, ops, Colours::Constant(3, 3, 0.5), {}), std::invalid_argument);
}
