#include <pybind11/stl.h>

#include "convert.h"
#include "segrefine/cut.h"

namespace py = pybind11;

namespace segrefine::python {
namespace {

// One field of a curve dict as a C-contiguous array of `count` rows (or any rows when count < 0).
template <typename T>
py::array_t<T, py::array::c_style | py::array::forcecast> curve_field(const py::dict& curve, const char* key,
                                                                      const std::string& name, py::ssize_t count,
                                                                      py::ssize_t columns) {
  if (!curve.contains(key)) throw std::invalid_argument(name + ": missing '" + key + "'");
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(curve[key]);
  if (!a || (count >= 0 && a.shape(0) != count) || a.size() != a.shape(0) * columns)
    throw std::invalid_argument(name + "['" + key + "'] must be an array of " +
                                (count >= 0 ? std::to_string(count) : std::string("k")) + " rows of " +
                                std::to_string(columns));
  return a;
}

// Curves as refine returns them: dicts with edges, edge_t, faces, barycentric, closed and (optional) segments.
std::vector<Curve> to_curves(const py::list& curves) {
  std::vector<Curve> out;
  for (size_t c = 0; c < curves.size(); ++c) {
    const std::string name = "curves[" + std::to_string(c) + "]";
    if (!py::isinstance<py::dict>(curves[c])) throw std::invalid_argument(name + " must be a dict (as refine returns)");
    const py::dict d = curves[c].cast<py::dict>();
    const auto edges = curve_field<std::int64_t>(d, "edges", name, -1, 1);
    const py::ssize_t k = edges.shape(0);
    const auto edge_t = curve_field<double>(d, "edge_t", name, k, 1);
    const auto faces = curve_field<std::int64_t>(d, "faces", name, k, 1);
    const auto barycentric = curve_field<double>(d, "barycentric", name, k, 3);
    Curve curve;
    curve.closed = d.contains("closed") && d["closed"].cast<bool>();
    if (d.contains("segments")) {
      const auto labels = d["segments"].cast<std::pair<int, int>>();
      curve.label_a = labels.first, curve.label_b = labels.second;
    }
    for (py::ssize_t i = 0; i < k; ++i) {
      CurvePoint p;
      if (edges.at(i) < -1 || edges.at(i) > INT32_MAX || faces.at(i) < -1 || faces.at(i) > INT32_MAX)
        throw std::invalid_argument(name + ": point " + std::to_string(i) + " has an edge or face id out of range");
      p.edge = static_cast<int>(edges.at(i));
      p.edge_t = edge_t.at(i);
      p.face = static_cast<int>(faces.at(i));
      p.barycentric = Vec3(barycentric.at(i, 0), barycentric.at(i, 1), barycentric.at(i, 2));
      curve.points.push_back(p);
    }
    out.push_back(std::move(curve));
  }
  return out;
}

template <typename Matrix>
py::array_t<typename Matrix::Scalar> rows_to_numpy(const Matrix& M, std::vector<py::ssize_t> shape) {
  py::array_t<typename Matrix::Scalar> a(shape);
  const Eigen::Matrix<typename Matrix::Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = M;
  std::copy(row_major.data(), row_major.data() + row_major.size(), a.mutable_data());
  return a;
}

// A float array with `rows` rows (any trailing shape, flattened to columns), e.g. (n, k) or (m, 3, k).
Eigen::MatrixXd to_values(const py::object& object, const char* name, py::ssize_t rows, py::ssize_t first_dims,
                          std::vector<py::ssize_t>& trailing) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!a || a.ndim() < first_dims || a.shape(0) * (first_dims == 2 ? a.shape(1) : 1) != rows ||
      (first_dims == 2 && a.shape(1) != 3))
    throw std::invalid_argument(std::string(name) + " must be a float array with " +
                                (first_dims == 2 ? "shape (m, 3, ...) for the m faces" : "one row per vertex"));
  trailing.assign(a.shape() + first_dims, a.shape() + a.ndim());
  const py::ssize_t columns = rows > 0 ? a.size() / rows : 0;
  Eigen::MatrixXd out(rows, columns);
  for (py::ssize_t r = 0; r < rows; ++r)
    for (py::ssize_t c = 0; c < columns; ++c) out(r, c) = a.data()[r * columns + c];
  return out;
}

}  // namespace

void bind_cut(py::module_& m) {
  m.def(
      "cut",
      [](const py::array& V, const py::array& F, const py::list& curves, const py::array& vertex_labels,
         double snap_tolerance, const py::object& vertex_data, const py::object& corner_data) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const IntVector labels = to_int_vector(vertex_labels, "vertex_labels", v.rows());
        const std::vector<Curve> c = to_curves(curves);
        std::vector<py::ssize_t> vertex_shape, corner_shape;
        Eigen::MatrixXd vertex_values, corner_values;
        if (!vertex_data.is_none()) vertex_values = to_values(vertex_data, "vertex_data", v.rows(), 1, vertex_shape);
        if (!corner_data.is_none())
          corner_values = to_values(corner_data, "corner_data", 3 * f.rows(), 2, corner_shape);
        CutOptions options;
        options.snap_tolerance = snap_tolerance;
        CutResult cut;
        {
          py::gil_scoped_release release;
          cut = cut_mesh(v, f, c, labels, options);
          if (!vertex_data.is_none()) vertex_values = interpolate_vertex_values(cut, vertex_values);
          if (!corner_data.is_none()) corner_values = interpolate_corner_values(cut, corner_values);
        }
        const py::ssize_t n = cut.V.rows(), faces = cut.F.rows();
        py::dict out;
        out["V"] = rows_to_numpy(cut.V, {n, 3});
        out["F"] = rows_to_numpy(cut.F, {faces, 3});
        out["face_labels"] = rows_to_numpy(cut.face_labels, {faces});
        out["face_parents"] = rows_to_numpy(cut.face_parents, {faces});
        out["corner_barycentric"] = rows_to_numpy(cut.corner_barycentric, {faces, 3, 3});
        IntVector kinds(n);
        for (py::ssize_t k = 0; k < n; ++k) kinds[k] = static_cast<int>(cut.origin_kind[k]);
        out["origin_kind"] = rows_to_numpy(kinds, {n});
        out["origin_index"] = rows_to_numpy(cut.origin_index, {n});
        out["origin_vertices"] = rows_to_numpy(cut.origin_vertices, {n, 3});
        out["origin_weights"] = rows_to_numpy(cut.origin_weights, {n, 3});
        out["curve_edges"] = rows_to_numpy(cut.curve_edges, {cut.curve_edges.rows(), 2});
        out["snapped_points"] = cut.snapped_points;
        if (!vertex_data.is_none()) {
          vertex_shape.insert(vertex_shape.begin(), n);
          out["vertex_data"] = rows_to_numpy(vertex_values, vertex_shape);
        }
        if (!corner_data.is_none()) {
          corner_shape.insert(corner_shape.begin(), {faces, 3});
          out["corner_data"] = rows_to_numpy(corner_values, corner_shape);
        }
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("curves"), py::arg("vertex_labels"), py::kw_only(),
      py::arg("snap_tolerance") = CutOptions().snap_tolerance, py::arg("vertex_data") = py::none(),
      py::arg("corner_data") = py::none(),
      "Cuts the mesh along curves (as refine returns them: dicts with edges, edge_t, faces, barycentric, closed,\n"
      "segments): every curve point on an edge splits it, junctions split their face, crossed faces are\n"
      "re-triangulated, and each face gets the label of the region it lies in (from vertex_labels, int (n,):\n"
      "refine's 'vertex_labels'). Points closer than snap_tolerance x the bounding box's diagonal to a vertex, a\n"
      "side or each other are snapped (rule in cut.h, docs/cut.md).\n"
      "Returns a dict: V float64 (n', 3) (the input's vertices first, in order), F int32 (m', 3), face_labels,\n"
      "face_parents (the input face of each face), corner_barycentric (m', 3, 3) (each corner in its parent face),\n"
      "origin_kind int32 (n',) (0 input vertex, 1 edge point, 2 point inside a face), origin_index (the vertex,\n"
      "edge or face), origin_vertices int32 (n', 3) and origin_weights (n', 3) with V' = sum_k w_k V[i_k],\n"
      "curve_edges int32 (k, 2) (the cut mesh's edges along the curves), snapped_points; with vertex_data\n"
      "(n, ...) or corner_data (m, 3, ...) float arrays also their interpolation on the cut mesh (n', ...) and\n"
      "(m', 3, ...). Raises ValueError for invalid meshes, curves or labels, and curves that cross or do not\n"
      "separate the labels.");
  m.def(
      "extract_part",
      [](const py::array& V, const py::array& F, const py::array& face_labels, int label) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        const IntVector labels = to_int_vector(face_labels, "face_labels", f.rows());
        MeshPart part;
        {
          py::gil_scoped_release release;
          part = extract_part(v, f, labels, label);
        }
        return py::make_tuple(rows_to_numpy(part.V, {part.V.rows(), 3}), rows_to_numpy(part.F, {part.F.rows(), 3}),
                              rows_to_numpy(part.vertices, {part.vertices.rows()}),
                              rows_to_numpy(part.faces, {part.faces.rows()}));
      },
      py::arg("V"), py::arg("F"), py::arg("face_labels"), py::arg("label"),
      "One segment of a mesh (e.g. cut's V, F, face_labels) as a mesh of its own: (V_part, F_part, vertices,\n"
      "faces), vertices and faces the mesh's ids behind the part's. A vertex where the part pinches (its faces\n"
      "around it form several fans) appears once per fan, so every part is a manifold mesh.");
}

}  // namespace segrefine::python
