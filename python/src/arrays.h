#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::python {

namespace py = pybind11;

// Raises the Python exception that fits the failure: ValueError for bad input (a config
// with its file:line, a wrong shape), OSError for files, RuntimeError otherwise. The
// message is the CLI's, unchanged.
[[noreturn]] inline void Raise(const Status& s) {
  switch (s.kind()) {
    case ErrorKind::kBadInput:
      throw py::value_error(s.message());
    case ErrorKind::kIo:
      PyErr_SetString(PyExc_OSError, s.message().c_str());
      throw py::error_already_set();
    default:
      throw std::runtime_error(s.message());
  }
}

template <typename T>
T Unwrap(Result<T> r) {
  if (!r.ok()) Raise(r.status());
  return std::move(r).value();
}

// A float32 array of exactly `shape`, C-contiguous, with finite values. No conversion: an
// array of another dtype or shape is an error naming what was expected and what came, so a
// float64 action array is never copied silently on every step.
inline std::string ShapeText(const py::ssize_t* dims, size_t n) {
  std::string out = "[";
  for (size_t i = 0; i < n; ++i) out += (i ? ", " : "") + std::to_string(dims[i]);
  return out + "]";
}

inline const float* CheckedFloats(const py::array& a, const std::vector<py::ssize_t>& shape,
                                  const std::string& what) {
  // Checked on every step: the messages are built only on a failure.
  if (!a.dtype().is(py::dtype::of<float>())) {
    throw py::type_error(what + ": dtype " + std::string(py::str(a.dtype())) +
                         ", expected float32 (np.float32) of shape " +
                         ShapeText(shape.data(), shape.size()));
  }
  bool same = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t i = 0; same && i < shape.size(); ++i) same = a.shape(i) == shape[i];
  if (!same) {
    throw py::value_error(what + ": shape " + ShapeText(a.shape(), static_cast<size_t>(a.ndim())) +
                          ", expected " + ShapeText(shape.data(), shape.size()));
  }
  if (!(a.flags() & py::array::c_style)) {
    throw py::value_error(what + ": not C-contiguous (use np.ascontiguousarray)");
  }
  const auto* data = static_cast<const float*>(a.data());
  const py::ssize_t n = a.size();  // a product over the shape: hoisted by hand
  // An exponent of all ones is an infinity or a NaN; as an integer test the loop vectorises.
  uint32_t non_finite = 0;
  for (py::ssize_t i = 0; i < n; ++i) {
    uint32_t bits;
    std::memcpy(&bits, data + i, sizeof bits);
    non_finite |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  if (non_finite != 0) {
    for (py::ssize_t i = 0; i < n; ++i) {
      if (!std::isfinite(data[i])) {
        throw py::value_error(what + ": element " + std::to_string(i) + " is " +
                              std::to_string(data[i]) + " (non-finite)");
      }
    }
  }
  return data;
}

// A read-only numpy view of `data` (owned by `owner`, which the view keeps alive).
template <typename T>
py::array View(const T* data, const std::vector<py::ssize_t>& shape, const py::object& owner) {
  py::array_t<T> a(shape, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return std::move(a);
}

}  // namespace flotilla::python
