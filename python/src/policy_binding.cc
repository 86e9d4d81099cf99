#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/policy_structure.h"
#include "policy/policy_controller.h"
#include "policy/policy_file.h"
#include "policy/policy_runtime.h"
#include "python/src/arrays.h"
#include "python/src/bindings.h"
#include "python/src/scenario_file.h"

namespace flotilla::python {
namespace {

// A policy.pb run by the actors' Eigen runtime. Data path: obs [E, K, D] or [K, D] float32
// -> PolicyRuntime::Act (sized for the largest E seen so far) -> actions [E, K, 2].
class PyPolicy {
 public:
  explicit PyPolicy(const std::string& path) : path_(path) {
    params_ = Unwrap(policy::LoadPolicy(path, &meta_));
  }

  bool shared() const { return params_.agents.size() == 1; }
  const PolicyParams& params() const { return params_; }
  const policy::PolicyMeta& meta() const { return meta_; }
  const std::string& path() const { return path_; }

  py::array Act(const py::array& obs) {
    const bool batched = obs.ndim() == 3;
    if (obs.ndim() != 2 && !batched) {
      throw py::value_error("obs: " + std::to_string(obs.ndim()) +
                            " dimensions, expected [E, K, obs_dim] or [K, obs_dim]");
    }
    const py::ssize_t e = batched ? obs.shape(0) : 1;
    const py::ssize_t k = obs.shape(batched ? 1 : 0);
    if (!shared() && k != static_cast<py::ssize_t>(params_.agents.size())) {
      throw py::value_error("obs: " + std::to_string(k) + " agent rows, but " + path_ + " has " +
                            std::to_string(params_.agents.size()) + " networks (one per USV)");
    }
    if (e < 1 || k < 1) throw py::value_error("obs: empty");
    std::vector<py::ssize_t> shape = {k, static_cast<py::ssize_t>(params_.obs_dim)};
    if (batched) shape.insert(shape.begin(), e);
    const float* x = CheckedFloats(obs, shape, "obs");
    if (!runtime_ || e > max_envs_ || k > rows_) {
      max_envs_ = std::max(e, max_envs_);
      rows_ = std::max(k, rows_);
      runtime_ = std::make_unique<policy::PolicyRuntime>(params_, meta_.version,
                                                         static_cast<int>(max_envs_),
                                                         shared() ? static_cast<int>(rows_) : 0);
    }
    shape.back() = params_.action_dim;
    py::array_t<float> out(shape);
    runtime_->Act(x, static_cast<int>(e), out.mutable_data(), static_cast<int>(k));
    return std::move(out);
  }

 private:
  std::string path_;
  PolicyParams params_;
  policy::PolicyMeta meta_;
  std::unique_ptr<policy::PolicyRuntime> runtime_;
  py::ssize_t max_envs_ = 0, rows_ = 0;
};

// One network's layers from (W, b) pairs: W [outputs, inputs], b [outputs].
std::vector<DenseLayer> Layers(const py::sequence& pairs, size_t network) {
  std::vector<DenseLayer> layers;
  for (size_t l = 0; l < pairs.size(); ++l) {
    const std::string where = "agents[" + std::to_string(network) + "][" + std::to_string(l) + "]";
    const py::sequence pair = pairs[l].cast<py::sequence>();
    if (pair.size() != 2) throw py::value_error(where + ": expected a (W, b) pair");
    using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
    const Floats w = Floats::ensure(pair[0]);
    const Floats b = Floats::ensure(pair[1]);
    if (!w || w.ndim() != 2)
      throw py::value_error(where + ": W must be a 2-D array [outputs, inputs]");
    if (!b || b.ndim() != 1 || b.shape(0) != w.shape(0)) {
      throw py::value_error(where + ": b must be 1-D with W's " + std::to_string(w.shape(0)) +
                            " outputs");
    }
    DenseLayer d;
    d.rows = static_cast<uint32_t>(w.shape(0));
    d.cols = static_cast<uint32_t>(w.shape(1));
    d.weight.assign(w.data(), w.data() + w.size());
    d.bias.assign(b.data(), b.data() + b.size());
    for (float v : d.weight) {
      if (!std::isfinite(v)) throw py::value_error(where + ": W has a non-finite value");
    }
    for (float v : d.bias) {
      if (!std::isfinite(v)) throw py::value_error(where + ": b has a non-finite value");
    }
    layers.push_back(std::move(d));
  }
  if (layers.empty()) throw py::value_error("agents[" + std::to_string(network) + "]: no layers");
  return layers;
}

void WritePolicy(const std::string& path, const py::sequence& agents,
                 const std::string& scenario_file, const std::string& hidden_activation,
                 const std::string& output_activation, uint64_t version) {
  const auto cfg = LoadScenarioFile(scenario_file);
  if (agents.size() == 0)
    throw py::value_error("agents: empty (one network per USV, or one shared)");
  for (const std::string* a : {&hidden_activation, &output_activation}) {
    if (!policy::PolicyRuntime::KnownActivation(*a)) {
      throw py::value_error("activation '" + *a + "' is none of relu, tanh, linear");
    }
  }
  PolicyParams params;
  params.hidden_activation = hidden_activation;
  params.output_activation = output_activation;
  for (size_t n = 0; n < agents.size(); ++n) {
    params.agents.push_back(Layers(agents[n].cast<py::sequence>(), n));
  }
  params.obs_dim = params.agents[0].front().cols;
  params.action_dim = params.agents[0].back().rows;
  for (size_t n = 0; n < params.agents.size(); ++n) {
    const std::string problem = LayerProblem(params.agents[n], params.obs_dim, params.action_dim);
    if (!problem.empty()) throw py::value_error("agents[" + std::to_string(n) + "]: " + problem);
  }
  policy::PolicyMeta meta;
  meta.version = version;
  meta.scenario_name = cfg->name;
  meta.observation = sim::ObservationName(cfg->observation);
  meta.num_usvs = static_cast<uint32_t>(cfg->num_usvs);
  if (Status s = policy::SavePolicy(path, params, meta); !s.ok()) Raise(s);
  // The same check `flotilla eval --policy` makes: a file that does not fit is not left behind.
  Result<std::unique_ptr<sim::Controller>> fits = policy::LoadPolicyController(path, *cfg);
  if (!fits.ok()) {
    std::remove(path.c_str());
    Raise(fits.status());
  }
}

}  // namespace

void BindPolicy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy", R"doc(
A policy.pb file (from `flotilla train` or write_policy) run by the actors' Eigen runtime.

Policy(path); act(obs) takes float32 [E, K, obs_dim] or [K, obs_dim] and returns the
deterministic actions, float32 [..., 2] in [-1, 1].)doc")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("act", &PyPolicy::Act, py::arg("obs"))
      .def("__call__", &PyPolicy::Act, py::arg("obs"))
      .def_property_readonly("path", &PyPolicy::path)
      .def_property_readonly("obs_dim", [](const PyPolicy& p) { return p.params().obs_dim; })
      .def_property_readonly("action_dim", [](const PyPolicy& p) { return p.params().action_dim; })
      .def_property_readonly("num_networks",
                             [](const PyPolicy& p) { return p.params().agents.size(); })
      .def_property_readonly("shared", &PyPolicy::shared,
                             "one network acting for every USV, at any K")
      .def_property_readonly("version", [](const PyPolicy& p) { return p.meta().version; })
      .def_property_readonly("scenario_name",
                             [](const PyPolicy& p) { return p.meta().scenario_name; })
      .def_property_readonly("observation", [](const PyPolicy& p) { return p.meta().observation; })
      .def_property_readonly("num_usvs", [](const PyPolicy& p) { return p.meta().num_usvs; });

  m.def("write_policy", &WritePolicy, py::arg("path"), py::arg("agents"), py::arg("scenario_file"),
        py::arg("hidden_activation") = "relu", py::arg("output_activation") = "tanh",
        py::arg("version") = 0, R"doc(
Writes a policy.pb that `flotilla eval`, `flotilla-actor` and Policy run.

agents: one network per USV of scenario_file (or one, shared by every USV), each a list of
(W, b) pairs from input to output, W of shape [outputs, inputs]: an MLP y = act(W x + b)
with hidden_activation between layers and output_activation (tanh: actions in [-1, 1]) last.
The file is checked against the scenario as `flotilla eval --policy` checks it.)doc");
}

}  // namespace flotilla::python
