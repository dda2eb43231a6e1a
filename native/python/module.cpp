// _segrefine: the thin Python face of the native core. One bind_<area>.cpp per area.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace segrefine::python {
void bind_operators(py::module_& m);
void bind_io(py::module_& m);
void bind_options(py::module_& m);
void bind_refine(py::module_& m);
void bind_cut(py::module_& m);
}  // namespace segrefine::python

PYBIND11_MODULE(_segrefine, m) {
  m.doc() = "segrefine native core: mesh segmentation refinement (Kaplansky & Tal 2009)";
  m.attr("__version__") = SEGREFINE_VERSION;
  m.attr("python_version") = PY_VERSION;
  segrefine::python::bind_operators(m);
  segrefine::python::bind_io(m);
  segrefine::python::bind_options(m);
  segrefine::python::bind_refine(m);
  segrefine::python::bind_cut(m);
}
