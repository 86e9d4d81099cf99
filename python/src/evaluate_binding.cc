#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "policy/policy_controller.h"
#include "python/src/arrays.h"
#include "python/src/bindings.h"
#include "python/src/scenario_file.h"
#include "sim/apf_controller.h"
#include "sim/evaluate.h"

namespace flotilla::python {
namespace {

// A Python callable as a controller: obs float32 [K, D] in, actions [K, 2] out, checked
// like VecEnv's actions. Runs with the GIL held (evaluate() keeps it for callables).
class CallableController : public sim::Controller {
 public:
  explicit CallableController(py::object fn) : fn_(std::move(fn)) {}
  void Act(const sim::Env& env, const float* obs, float* actions) override {
    const int k = env.num_usvs();
    py::array_t<float> o({k, env.obs_dim()});
    std::copy(obs, obs + static_cast<size_t>(k) * env.obs_dim(), o.mutable_data());
    const py::object out = fn_(o);
    const py::array a = py::array::ensure(out);
    if (!a)
      throw py::type_error("controller: returned " + std::string(py::str(out.get_type())) +
                           ", expected a float32 array [K, 2]");
    const float* x = CheckedFloats(a, {k, sim::Env::kActionDim}, "controller's actions");
    std::copy(x, x + static_cast<size_t>(k) * sim::Env::kActionDim, actions);
  }

 private:
  py::object fn_;
};

py::dict Evaluate(const std::string& scenario_file, const py::object& controller, int episodes,
                  uint64_t seed) {
  if (episodes < 1)
    throw py::value_error("episodes: " + std::to_string(episodes) + ", must be >= 1");
  const auto cfg = LoadScenarioFile(scenario_file);
  std::unique_ptr<sim::Controller> c;
  std::string label;
  bool native = true;  // runs without Python: the GIL is released
  if (py::isinstance<py::str>(controller)) {
    label = controller.cast<std::string>();
    if (label == "apf") {
      if (cfg->residual_apf) {
        throw py::value_error(scenario_file +
                              ": action_base: APF adds APF's action to every action, so APF "
                              "would act twice; evaluate 'apf' on the scenario without it");
      }
      c = std::make_unique<sim::ApfController>();
    } else if (label == "random") {
      c = std::make_unique<sim::RandomController>(seed);
    } else {
      throw py::value_error("controller: '" + label +
                            "' is none of apf, random (or pass a Policy or a callable)");
    }
  } else if (py::hasattr(controller, "path") && py::hasattr(controller, "act") &&
             py::hasattr(controller, "num_networks")) {
    const std::string path = controller.attr("path").cast<std::string>();
    c = Unwrap(policy::LoadPolicyController(path, *cfg));
    label = "policy:" + path;
  } else if (PyCallable_Check(controller.ptr())) {
    c = std::make_unique<CallableController>(controller);
    label = "python";
    native = false;
  } else {
    throw py::type_error("controller: expected 'apf', 'random', a Policy or a callable");
  }
  sim::EvalSummary s;
  if (native) {
    py::gil_scoped_release unlocked;
    s = sim::Evaluate(*cfg, *c, episodes, seed);
  } else {
    s = sim::Evaluate(*cfg, *c, episodes, seed);
  }
  py::dict out;
  out["scenario"] = cfg->name;
  out["controller"] = label;
  out["episodes"] = s.episodes;
  out["seed"] = seed;
  for (const auto& [key, value] : sim::SummaryFields(s)) out[py::str(key)] = value;
  return out;
}

}  // namespace

void BindEvaluate(py::module_& m) {
  m.def("evaluate", &Evaluate, py::arg("scenario_file"), py::arg("controller") = "apf",
        py::arg("episodes") = 100, py::arg("seed") = 1, R"doc(
Runs `episodes` episodes of scenario_file from `seed` under a controller and returns the
metrics `flotilla eval --json` prints, as a dict with the same keys and values.

controller: "apf" (the Hungarian assignment + potential-field baseline), "random", a
Policy, or a callable taking obs float32 [K, obs_dim] and returning actions float32 [K, 2].
Every controller sees the same episodes for the same seed.)doc");
}

}  // namespace flotilla::python
