// Mesh files, automatic segmentation and benchmark metrics.
#include <pybind11/stl.h>

#include "convert.h"
#include "segrefine/mesh_io.h"
#include "segrefine/metrics.h"
#include "segrefine/sdf_segmentation.h"

namespace py = pybind11;

namespace segrefine::python {
namespace {

py::array_t<std::int32_t> to_int32_array(const IntVector& v) {
  py::array_t<std::int32_t> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

}  // namespace

void bind_io(py::module_& m) {
  m.def(
      "read_mesh",
      [](const std::string& path) {
        Vertices V;
        Faces F;
        {
          py::gil_scoped_release release;
          read_mesh(path, V, F);
        }
        py::array_t<double> v({V.rows(), Eigen::Index(3)});
        py::array_t<std::int32_t> f({F.rows(), Eigen::Index(3)});
        std::copy(V.data(), V.data() + V.size(), v.mutable_data());
        std::copy(F.data(), F.data() + F.size(), f.mutable_data());
        return py::make_tuple(v, f);
      },
      py::arg("path"),
      "Reads an OFF, OBJ or PLY mesh (CGAL's readers): (V float64 (n, 3), F int32 (m, 3)). Polygons become fans of\n"
      "triangles. Raises ValueError('<path>: <reason>') on missing, empty or unreadable files.");
  m.def(
      "segment_sdf",
      [](const py::array& V, const py::array& F, int clusters, double smoothing) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        IntVector labels;
        {
          py::gil_scoped_release release;
          labels = segment_sdf(v, f, clusters, smoothing);
        }
        return to_int32_array(labels);
      },
      py::arg("V"), py::arg("F"), py::arg("clusters") = 5, py::arg("smoothing") = 0.26,
      "CGAL Shape Diameter Function segmentation: int32 (m,) segment ids in face order.\n"
      "V: float64 (n, 3); F: int32 or int64 (m, 3), consistently oriented. clusters: SDF clusters (segments are\n"
      "their connected components, usually more); smoothing: graph-cut lambda in [0, 1].");
  m.def(
      "evaluate_segmentation",
      [](const py::array& V, const py::array& F, const py::array& labels, const py::array& truth) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const IntVector a = to_int_vector(labels, "labels", f.rows()), b = to_int_vector(truth, "truth", f.rows());
        SegmentationScores s;
        {
          py::gil_scoped_release release;
          s = evaluate_segmentation(v, f, a, b);
        }
        py::dict out;
        for (const auto& [name, value] : named_scores(s)) out[py::str(name)] = value;
        out["CD_defined"] = s.cd_defined;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("labels"), py::arg("truth"),
      "Princeton benchmark metrics of `labels` against `truth` (integer (m,) face labels, -1 = unlabelled):\n"
      "dict with CD (NaN when undefined, see CD_defined), HD, Rm, Rf, RI (as 1 - Rand Index), GCEf, LCEf, GCEa, LCEa.");
}

}  // namespace segrefine::python
