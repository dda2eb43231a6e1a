#include "convert.h"

#include <stdexcept>

namespace py = pybind11;

namespace segrefine::python {
namespace {

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void require_n_by_3(const py::array& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw std::invalid_argument(std::string(name) + " must have shape (n, 3), got " + shape_of(a));
}

}  // namespace

Vertices to_vertices(const py::array& V) {
  require_n_by_3(V, "V");
  if (!py::isinstance<py::array_t<double>>(V))
    throw std::invalid_argument("V must be float64, got " + std::string(py::str(V.dtype())));
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(V);
  Vertices out(a.shape(0), 3);
  std::copy(a.data(), a.data() + a.size(), out.data());
  return out;
}

Faces to_faces(const py::array& F) {
  require_n_by_3(F, "F");
  Faces out(F.shape(0), 3);
  if (py::isinstance<py::array_t<std::int32_t>>(F)) {
    auto a = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(F);
    std::copy(a.data(), a.data() + a.size(), out.data());
  } else if (py::isinstance<py::array_t<std::int64_t>>(F)) {
    auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(F);
    for (py::ssize_t i = 0; i < a.size(); ++i) {
      const std::int64_t x = a.data()[i];
      if (x < INT32_MIN || x > INT32_MAX)
        throw std::invalid_argument("F: index " + std::to_string(x) + " at face " + std::to_string(i / 3) +
                                    " does not fit in 32 bits");
      out.data()[i] = static_cast<int>(x);
    }
  } else {
    throw std::invalid_argument("F must be int32 or int64, got " + std::string(py::str(F.dtype())));
  }
  return out;
}

IntVector to_int_vector(const py::array& a, const char* name, py::ssize_t expected_size) {
  if (a.ndim() != 1 || a.shape(0) != expected_size)
    throw std::invalid_argument(std::string(name) + " must have shape (" + std::to_string(expected_size) + ",), got " +
                                shape_of(a));
  if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u')
    throw std::invalid_argument(std::string(name) + " must be an integer array, got " +
                                std::string(py::str(a.dtype())));
  auto b = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  IntVector out(expected_size);
  for (py::ssize_t i = 0; i < expected_size; ++i) {
    const std::int64_t x = b.data()[i];
    if (x < -1 || x > INT32_MAX)
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string(x) +
                                  " is not a label (-1 or a non-negative integer)");
    out(i) = static_cast<int>(x);
  }
  return out;
}

py::object to_scipy_csr(const SparseMatrix& M) {
  SparseMatrix C = M;
  C.makeCompressed();
  const auto nnz = C.nonZeros();
  py::array_t<double> data(nnz);
  py::array_t<std::int32_t> indices(nnz), indptr(C.rows() + 1);
  std::copy(C.valuePtr(), C.valuePtr() + nnz, data.mutable_data());
  std::copy(C.innerIndexPtr(), C.innerIndexPtr() + nnz, indices.mutable_data());
  std::copy(C.outerIndexPtr(), C.outerIndexPtr() + C.rows() + 1, indptr.mutable_data());
  auto csr = py::module_::import("scipy.sparse").attr("csr_matrix");
  return csr(py::make_tuple(data, indices, indptr), py::arg("shape") = py::make_tuple(C.rows(), C.cols()));
}

}  // namespace segrefine::python
