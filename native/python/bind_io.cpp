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

// A str or os.PathLike naming a file, as text.
std::string to_path(const py::object& path_like) {
  if (!py::isinstance<py::str>(path_like) && !py::hasattr(path_like, "__fspath__"))
    throw std::invalid_argument("path must be a str or os.PathLike, got " +
                                std::string(py::str(py::type::handle_of(path_like).attr("__name__"))));
  const py::object fspath = py::module_::import("os").attr("fspath")(path_like);
  if (!py::isinstance<py::str>(fspath)) throw std::invalid_argument("path must name a file as text, not bytes");
  return fspath.cast<std::string>();
}

// refine()'s curves (dicts with points (k, 3) and closed) as polylines.
std::vector<CurvePolyline> to_polylines(const py::iterable& curves) {
  std::vector<CurvePolyline> out;
  for (const py::handle& c : curves) {
    CurvePolyline p;
    p.points = to_vertices(c["points"]);
    p.closed = c["closed"].cast<bool>();
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

void bind_io(py::module_& m) {
  static const std::string segment_doc =
      "CGAL Shape Diameter Function segmentation: int32 (m,) segment ids in face order.\n"
      "V: float64 (n, 3); F: int32 or int64 (m, 3), a closed, consistently oriented triangle mesh without zero-area\n"
      "faces. clusters: SDF clusters, 1 to " +
      std::to_string(kMaxSdfClusters) +
      " (segments are their connected\n"
      "components, usually more); fewer are used, with a UserWarning, when the mesh has fewer distinct SDF values.\n"
      "smoothing: graph-cut lambda in [0, 1]. Raises ValueError naming the problem.";
  m.def(
      "read_mesh",
      [](const py::object& path_like, const py::kwargs& extra) {
        refuse_unknown_keywords(extra, "read_mesh", "path");
        const std::string path = to_path(path_like);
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
      "read_labels",
      [](const py::object& path_like, Eigen::Index faces) {
        const std::string path = to_path(path_like);
        IntVector labels;
        {
          py::gil_scoped_release release;
          labels = read_labels(path, faces);
        }
        return to_int32_array(labels);
      },
      py::arg("path"), py::arg("faces"),
      "Reads a Princeton .seg file, one integer label per face (-1 = unlabelled): int32 (faces,). Raises\n"
      "ValueError('<path>:<line>: <reason>') for a non-integer line, a label below -1 or a count other than faces.");
  m.def(
      "write_labels",
      [](const py::object& path_like, const py::object& labels) {
        const std::string path = to_path(path_like);
        const IntVector l = to_int_vector(labels, "labels", static_cast<py::ssize_t>(py::len(labels)));
        py::gil_scoped_release release;
        write_labels(path, l);
      },
      py::arg("path"), py::arg("labels"), "Writes integer (m,) labels as a .seg file (one per line), as the CLI does.");
  m.def(
      "write_curves_obj",
      [](const py::object& path_like, const py::iterable& curves) {
        const std::string path = to_path(path_like);
        const std::vector<CurvePolyline> polylines = to_polylines(curves);
        py::gil_scoped_release release;
        write_curves_obj(path, polylines);
      },
      py::arg("path"), py::arg("curves"),
      "Writes refine()'s curves (dicts with points (k, 3) and closed) as OBJ polylines, as the CLI's --out-curves.");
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
      py::arg("V"), py::arg("F"), py::arg("clusters") = 5, py::arg("smoothing") = 0.26, segment_doc.c_str());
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
