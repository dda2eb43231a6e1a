// libFuzzer target for refine() on small generated meshes. The bytes choose (FuzzedDataProvider):
// a mesh (a grid of 2..6 squares a side with heights, an icosphere, a torus), face labels in runs (-1 .. 4), the
// criterion (with its indicator or colours) and the options, valid ones mostly and invalid ones sometimes.
// refine either refuses with std::invalid_argument or returns a result that keeps its contract (labels from the
// input's, finite curves and energies); anything else aborts.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include "segrefine/refine.h"
#include "test_meshes.h"

namespace {

using namespace segrefine;

void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "contract broken: %s\n", what);
    std::abort();
  }
}

template <typename T, size_t N>
T pick(FuzzedDataProvider& in, const T (&values)[N]) {
  return values[in.ConsumeIntegralInRange<size_t>(0, N - 1)];
}

test_meshes::Mesh make_mesh(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 2)) {
    case 0: {
      const int n = in.ConsumeIntegralInRange(2, 6);
      test_meshes::Mesh m = test_meshes::grid(n, n);
      for (Eigen::Index v = 0; v < m.V.rows(); ++v) m.V(v, 2) = 0.1 * in.ConsumeIntegralInRange(-3, 3) / n;
      return m;
    }
    case 1:
      return test_meshes::icosphere(1);
    default:
      return test_meshes::parametric(8, 6, true, false, true, [](double s, double t) {
        const double a = 2 * M_PI * s, b = 2 * M_PI * t, r = 1 + 0.4 * std::cos(b);
        return Vec3(r * std::cos(a), r * std::sin(a), 0.4 * std::sin(b));
      });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const test_meshes::Mesh m = make_mesh(in);
  const int num_faces = static_cast<int>(m.F.rows()), num_vertices = static_cast<int>(m.V.rows());

  IntVector labels(num_faces);
  for (int f = 0; f < num_faces;) {
    const int label = in.ConsumeIntegralInRange(-1, 4);
    const int run = in.ConsumeIntegralInRange(1, num_faces);
    for (int k = 0; k < run && f < num_faces; ++k) labels(f++) = label;
  }

  RefineOptions options;
  static const Criterion criteria[] = {Criterion::Concavity, Criterion::Constriction, Criterion::Colour,
                                       Criterion::Custom};
  options.criterion = pick(in, criteria);
  if (options.criterion == Criterion::Colour) {
    options.vertex_colours.resize(num_vertices, 3);
    for (Eigen::Index i = 0; i < options.vertex_colours.size(); ++i)
      options.vertex_colours.data()[i] = in.ConsumeIntegralInRange(0, 4) / 4.0;
    options.colour.measure = in.ConsumeBool() ? ColourMeasure::Hue : ColourMeasure::Lab;
  } else if (options.criterion == Criterion::Custom) {
    options.indicator.resize(num_vertices);
    for (int v = 0; v < num_vertices; ++v) options.indicator(v) = in.ConsumeIntegralInRange(0, 8) / 8.0;
  }
  FlowOptions& flow = options.flow;
  flow.scheme = in.ConsumeBool() ? Scheme::Explicit : Scheme::SemiImplicit;
  flow.divergence = in.ConsumeIntegralInRange(0, 7) ? Divergence::Weak : Divergence::Paper;
  flow.band_rings = in.ConsumeIntegralInRange(2, 7);
  flow.reinit_interval = in.ConsumeIntegralInRange(0, 40);
  flow.max_steps = in.ConsumeIntegralInRange(-2, 60);
  if (flow.max_steps == -1) flow.max_steps = 60;  // the automatic cap (10000 steps) is too slow for fuzzing
  static const double time_steps[] = {0, 0, 0, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1, -1};
  flow.time_step = pick(in, time_steps);
  static const double balloons[] = {0, 0, 0.5, -0.5};
  flow.balloon = pick(in, balloons);
  flow.keep_segments = in.ConsumeBool();
  detail::RefineSwitches switches;
  switches.flow.evolve_interfaces_once = in.ConsumeBool();
  static const double widths[] = {0.3, 0.3, 0, 0.1, 1, -1};
  options.search.width = pick(in, widths);
  static const double fidelities[] = {-1, 0, 0.02, 0.6, 2};  // -1: unset (automatic)
  const double fidelity = pick(in, fidelities);
  if (fidelity >= 0) options.search.fidelity = fidelity;
  options.single_level_set = in.ConsumeIntegralInRange(0, 3) == 0;
  // Not the default 0.06: these meshes are too coarse for it, and a working mesh split to a third of 0.06 sqrt(area)
  // (16384 faces for the grid of 8) takes the sanitized build over the 10 s a unit may take; at 0.2 it has about
  // 1500 and the same code runs.
  static const double vanishing_depths[] = {0.2, 0.2, 0, 0.5, 1e9, -1};
  options.search.vanishing_depth = pick(in, vanishing_depths);

  RefineResult result;
  try {
    result = detail::refine(m.V, m.F, labels, options, switches);
  } catch (const std::invalid_argument&) {
    return 0;  // a refusal with a reason
  } catch (const std::runtime_error& error) {
    // A flow that diverges stops with this reason (level_set_flow.cpp, bounded()) instead of returning garbage.
    require(std::string(error.what()).find("diverged") != std::string::npos, error.what());
    return 0;
  }
  const std::set<int> input_labels(labels.data(), labels.data() + labels.size());
  require(result.face_labels.size() == num_faces, "face_labels has another size than F");
  require(result.vertex_labels.size() == num_vertices, "vertex_labels has another size than V");
  for (int f = 0; f < num_faces; ++f) require(input_labels.count(result.face_labels(f)), "a new face label");
  for (int v = 0; v < num_vertices; ++v) require(input_labels.count(result.vertex_labels(v)), "a new vertex label");
  for (const Curve& c : result.curves.curves)
    for (const CurvePoint& p : c.points) {
      require(p.face >= 0 && p.face < num_faces, "a curve point's face is out of range");
      require(p.xyz.allFinite() && p.barycentric.allFinite(), "a non-finite curve point");
    }
  require(std::isfinite(result.report.energy_before) && std::isfinite(result.report.energy_after),
          "a non-finite energy");
  return 0;
}
