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
  static const std::string segment_doc =
      "CGAL Shape Diameter Function segmentation: int32 (m,) segment ids in face order.\n"
      "V: float64 (n, 3); F: int32 or int64 (m, 3), a closed, consistently oriented triangle mesh without zero-area\n"
      "faces. clusters: SDF clusters, 1 to " + std::to_string(kMaxSdfClusters) + " (segments are their connected\n"
      "components, usually more); fewer are used, with a UserWarning, when the mesh has fewer distinct SDF values.\n"
      "smoothing: graph-cut lambda in [0, 1]. Raises ValueError naming the problem.";
  m.def(
      "read_mesh",
      [](const py::object& path_like, const py::kwargs& extra) {
        refuse_unknown_keywords(extra, "read_mesh", "path");
        if (!py::isinstance<py::str>(path_like) && !py::hasattr(path_like, "__fspath__"))
          throw std::invalid_argument("path must be a str or os.PathLike, got " +
                                      std::string(py::str(py::type::handle_of(path_like).attr("__name__"))));
        const py::object fspath = py::module_::import("os").attr("fspath")(path_like);
        if (!py::isinstance<py::str>(fspath)) throw std::invalid_argument("path must name a file as text, not bytes");
        const std::string path = fspath.cast<std::string>();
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
      "Reads an OFF, OBJ or PLY mesh (CGAL's readers, after a check of the whole file): (V float64 (n, 3),\n"
      "F int32 (m, 3)). Polygons become fans of triangles. path: str or os.PathLike. Raises ValueError('<path>:\n"
      "<reason>' or '<path>:<line>: <reason>') on missing, empty, malformed or unreadable files.");
  m.def(
      "segment_sdf",
      [](const py::object& V, const py::object& F, const py::object& clusters_option,
         const py::object& smoothing_option, const py::kwargs& extra) {
        refuse_unknown_keywords(extra, "segment_sdf", "clusters, smoothing");
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const int clusters = to_int_option(clusters_option, "clusters");
        const double smoothing = to_double_option(smoothing_option, "smoothing");
        IntVector labels;
        int clusters_used = clusters;
        {
          py::gil_scoped_release release;
          labels = segment_sdf(v, f, clusters, smoothing, &clusters_used);
        }
        if (clusters_used < clusters) {
          const std::string note = "segment_sdf: " + std::to_string(clusters_used) + " clusters, not " +
                                   std::to_string(clusters) + ": the mesh has only " + std::to_string(clusters_used) +
                                   " distinct SDF values";
          if (PyErr_WarnEx(PyExc_UserWarning, note.c_str(), 1) < 0) throw py::error_already_set();
        }
        return to_int32_array(labels);
      },
      py::arg("V"), py::arg("F"), py::arg("clusters") = 5, py::arg("smoothing") = 0.26,
      segment_doc.c_str());
  m.def(
      "evaluate_segmentation",
      [](const py::object& V, const py::object& F, const py::object& labels, const py::object& truth,
         const py::kwargs& extra) {
        refuse_unknown_keywords(extra, "evaluate_segmentation", "V, F, labels, truth");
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
