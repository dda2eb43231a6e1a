// numpy <-> Eigen conversions with the checks every binding shares.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "segrefine/types.h"

namespace segrefine::python {

// V: float64 (n, 3). Other float dtypes are refused rather than silently converted.
Vertices to_vertices(const pybind11::array& V);
// F: int32 or int64 (m, 3).
Faces to_faces(const pybind11::array& F);
// Labels: integer (m,) array.
IntVector to_int_vector(const pybind11::array& a, const char* name, pybind11::ssize_t expected_size);
// scipy.sparse.csr_matrix from a row-major Eigen matrix.
pybind11::object to_scipy_csr(const SparseMatrix& M);

}  // namespace segrefine::python
