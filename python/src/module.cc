#include <pybind11/pybind11.h>

#include "python/src/bindings.h"

// flotilla._core: the simulator, the policy runtime and the evaluation of the C++ code, for
// the pure-Python package around it (python/flotilla/).
PYBIND11_MODULE(_core, m) {
  m.doc() = "Flotilla's simulator, policy runtime and evaluation (C++ core)";
  flotilla::python::BindVecEnv(m);
  flotilla::python::BindEnv(m);
  flotilla::python::BindPolicy(m);
  flotilla::python::BindEvaluate(m);
}
