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

std::string type_name(const py::handle& value) { return py::str(py::type::handle_of(value).attr("__name__")); }

// The value's type and a short repr: "str 'x'".
std::string describe(const py::handle& value) {
  std::string text = py::repr(value);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return type_name(value) + " " + text;
}

// An ndarray as it is, anything else through numpy.asarray (object arrays, from ragged lists or None, refused).
py::array as_array(const py::handle& value, const char* name) {
  py::object converted;
  if (py::isinstance<py::array>(value)) {
    converted = py::reinterpret_borrow<py::object>(value);
  } else {
    try {
      converted = py::module_::import("numpy").attr("asarray")(value);
    } catch (const py::error_already_set&) {
      converted = py::none();  // numpy refuses ragged lists
    }
  }
  if (!py::isinstance<py::array>(converted) ||
      std::string("OUSV").find(py::array(converted).dtype().kind()) != std::string::npos)
    throw std::invalid_argument(std::string(name) + " must be a numeric array, got " + describe(value));
  return py::reinterpret_borrow<py::array>(converted);
}

}  // namespace

int to_int_option(const py::handle& value, const char* name) {
  if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
    throw std::invalid_argument(std::string(name) + " must be an integer, got " + describe(value));
  const long long x = PyLong_AsLongLong(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).ptr());
  if (PyErr_Occurred() || x < INT32_MIN || x > INT32_MAX) {
    PyErr_Clear();
    throw std::invalid_argument(std::string(name) + " = " + std::string(py::repr(value)) + " is out of range");
  }
  return static_cast<int>(x);
}

double to_double_option(const py::handle& value, const char* name) {
  PyObject* object = value.ptr();
  if (!PyBool_Check(object) && !PyUnicode_Check(object) && !PyBytes_Check(object)) {
    const double x = PyFloat_AsDouble(object);
    if (!(x == -1.0 && PyErr_Occurred())) return x;
    PyErr_Clear();
  }
  throw std::invalid_argument(std::string(name) + " must be a number, got " + describe(value));
}

void refuse_unknown_keywords(const py::kwargs& extra, const char* function, const char* known) {
  for (const auto& item : extra)
    throw std::invalid_argument(std::string(function) + "() has no option '" + std::string(py::str(item.first)) +
                                "' (its options: " + known + ")");
}

Vertices to_vertices(const py::handle& value) {
  const py::array V = as_array(value, "V");
  require_n_by_3(V, "V");
  if (!py::isinstance<py::array_t<double>>(V))
    throw std::invalid_argument("V must be float64, got " + std::string(py::str(V.dtype())));
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(V);
  Vertices out(a.shape(0), 3);
  std::copy(a.data(), a.data() + a.size(), out.data());
  return out;
}

Faces to_faces(const py::handle& value) {
  const py::array F = as_array(value, "F");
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

IntVector to_int_vector(const py::handle& value, const char* name, py::ssize_t expected_size) {
  const py::array a = as_array(value, name);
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
