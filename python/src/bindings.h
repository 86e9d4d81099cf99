#pragma once

#include <pybind11/pybind11.h>

namespace flotilla::python {

// Each adds one part of the `flotilla` module's C++ core (flotilla._core).
void BindVecEnv(pybind11::module_& m);    // VecEnv: E envs stepped together, numpy in and out
void BindEnv(pybind11::module_& m);       // Env: one env, recorded and drawn (ParallelEnv's core)
void BindPolicy(pybind11::module_& m);    // Policy, write_policy: policy.pb files
void BindEvaluate(pybind11::module_& m);  // evaluate, apf_actions: the CLI's evaluation

}  // namespace flotilla::python
