// numpy <-> Eigen conversions with the checks every binding shares.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "segrefine/types.h"

namespace segrefine::python {

// Each converter takes any Python object: numpy arrays as they are, other objects through numpy.asarray (a nested
// list of floats becomes float64); what cannot become an array raises ValueError naming the argument.
// V: float64 (n, 3). Other float dtypes are refused rather than silently converted.
Vertices to_vertices(const pybind11::handle& V);
// F: int32 or int64 (m, 3).
Faces to_faces(const pybind11::handle& F);
// Labels: integer (m,) array.
IntVector to_int_vector(const pybind11::handle& a, const char* name, pybind11::ssize_t expected_size);

// Scalar options: ValueError("<name> must be an integer, got str 'x'") instead of pybind11's TypeError. An integer
// is anything with __index__ but bool; a number anything float() takes but bool and str.
int to_int_option(const pybind11::handle& value, const char* name);
double to_double_option(const pybind11::handle& value, const char* name);
// ValueError naming the first keyword of `extra` (a function's **kwargs) and the keywords the function takes.
void refuse_unknown_keywords(const pybind11::kwargs& extra, const char* function, const char* known);
// scipy.sparse.csr_matrix from a row-major Eigen matrix.
pybind11::object to_scipy_csr(const SparseMatrix& M);

}  // namespace segrefine::python
