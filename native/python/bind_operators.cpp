#include <pybind11/stl.h>

#include "convert.h"
#include "segrefine/operators.h"

namespace py = pybind11;

namespace segrefine::python {

// Each entry point assembles only the operator it returns (OperatorOptions{gradient, divergence}).

void bind_operators(py::module_& m) {
  m.def(
      "gradient_operator",
      [](const py::array& V, const py::array& F) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        SparseMatrix G;
        {
          py::gil_scoped_release release;
          G = build_operators(v, f, {}, OperatorOptions{true, false}).gradient;
        }
        return to_scipy_csr(G);
      },
      py::arg("V"), py::arg("F"),
      "Surface gradient operator (paper Eq. 6-7): scipy.sparse.csr_matrix of shape (3n, n), rows x0, y0, z0, x1, ...\n"
      "V: float64 (n, 3); F: int32 or int64 (m, 3). Raises ValueError on invalid meshes.");
  m.def(
      "divergence_operator",
      [](const py::array& V, const py::array& F) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        SparseMatrix D;
        {
          py::gil_scoped_release release;
          D = build_operators(v, f, {}, OperatorOptions{false, true}).divergence;
        }
        return to_scipy_csr(D);
      },
      py::arg("V"), py::arg("F"),
      "Surface divergence operator (paper Eq. 10): scipy.sparse.csr_matrix of shape (n, 3n), columns x0, y0, z0, "
      "x1, ...\nV: float64 (n, 3); F: int32 or int64 (m, 3). Raises ValueError on invalid meshes.");
  m.def(
      "local_fit_info",
      [](const py::array& V, const py::array& F) {
        const Vertices v = to_vertices(V);
        const Faces f = to_faces(F);
        DifferentialOperators ops;
        {
          py::gil_scoped_release release;
          ops = build_operators(v, f, {}, OperatorOptions{false, false});  // curvature only
        }
        const auto n = static_cast<py::ssize_t>(ops.fits.size());
        py::array_t<std::int32_t> kind(n);
        py::array_t<double> k_min(n), k_max(n), normals({n, py::ssize_t(3)});
        for (py::ssize_t i = 0; i < n; ++i) {
          kind.mutable_at(i) = static_cast<int>(ops.fits[i].kind);
          k_min.mutable_at(i) = ops.fits[i].k_min;
          k_max.mutable_at(i) = ops.fits[i].k_max;
          for (int c = 0; c < 3; ++c) normals.mutable_at(i, c) = ops.normals[i](c);
        }
        py::dict out;
        out["fit_kind"] = kind;
        out["k_min"] = k_min;
        out["k_max"] = k_max;
        out["normals"] = normals;
        return out;
      },
      py::arg("V"), py::arg("F"),
      "Per-vertex fit details: fit_kind (0 quadratic 1-ring, 1 quadratic 2-ring, 2 linear 1-ring, 3 linear 2-ring),\n"
      "principal curvatures k_min/k_max of the fitted surface w.r.t. normals (positive bending away from the normal).");
}

}  // namespace segrefine::python
