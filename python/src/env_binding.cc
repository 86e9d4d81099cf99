#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "python/src/arrays.h"
#include "python/src/bindings.h"
#include "python/src/scenario_file.h"
#include "sim/apf_controller.h"
#include "sim/env.h"
#include "sim/episode_image.h"
#include "sim/trajectory.h"

namespace flotilla::python {
namespace {

// One env of a one-fleet scenario, the core of the Python ParallelEnv. Data path: actions
// [K, 2] -> Env::Step -> fresh obs [K, D] and rewards [K] -> (when recording) the episode's
// frames -> render(): the episode so far as an RGB array, drawn like `flotilla render`.
class PyEnv {
 public:
  PyEnv(const std::string& scenario_file, uint64_t seed, bool record)
      : cfg_(LoadScenarioFile(scenario_file)), record_(record) {
    if (!cfg_->mix.empty()) {
      throw py::value_error(scenario_file + ": scenario '" + cfg_->name +
                            "' is a mixed fleet (mix_scenario_files): ParallelEnv takes one "
                            "fleet size; use VecEnv, or one member's scenario file");
    }
    Seed(seed);
    obs_.resize(static_cast<size_t>(k()) * env_->obs_dim());
    rewards_.resize(k());
  }

  int k() const { return cfg_->num_usvs; }
  int obs_dim() const { return env_->obs_dim(); }
  const sim::ScenarioConfig& scenario() const { return *cfg_; }
  // A new stream: the episodes of seed s, as `flotilla eval --seed s` runs them.
  void Seed(uint64_t seed) {
    env_ = std::make_unique<sim::Env>(*cfg_, seed, 0);
    stepped_ = false;
  }

  py::array Reset() {
    env_->Reset(obs_.data());
    trajectory_ = sim::Trajectory();
    if (record_) trajectory_.Add(*env_);
    stepped_ = true;
    done_ = false;
    return Copy(obs_, {k(), obs_dim()});
  }

  py::tuple Step(const py::array& actions) {
    if (!stepped_) throw std::runtime_error("step() before reset(): call reset() first");
    if (done_) throw std::runtime_error("step() after the episode ended: call reset() first");
    const float* a = CheckedFloats(actions, {k(), sim::Env::kActionDim}, "actions");
    const sim::StepResult r = env_->Step(a, obs_.data(), rewards_.data());
    if (record_) trajectory_.Add(*env_);
    done_ = r.done();
    const sim::StepInfo& i = env_->last_info();
    py::dict info;
    info["success"] = i.success;
    info["usv_collisions"] = i.usv_collisions;
    info["obstacle_collisions"] = i.obstacle_collisions;
    info["threat"] = i.threat_intrusions;
    info["disconnected"] = !i.connected;
    return py::make_tuple(Copy(obs_, {k(), obs_dim()}), Copy(rewards_, {k()}), r.terminal,
                          r.truncated, info);
  }

  py::array ApfActions() {
    if (!stepped_) throw std::runtime_error("apf_actions() before reset(): call reset() first");
    std::vector<float> actions(static_cast<size_t>(k()) * sim::Env::kActionDim);
    apf_.Act(*env_, obs_.data(), actions.data());
    return Copy(actions, {k(), sim::Env::kActionDim});
  }

  py::array Render(int size) {
    if (!record_) {
      throw std::runtime_error("render() needs render_mode='rgb_array' (the env records frames)");
    }
    if (size < 16 || size > 8000) {
      throw py::value_error("size: " + std::to_string(size) + ", must be in [16, 8000]");
    }
    const std::string caption = cfg_->name + "  step " +
                                std::to_string(trajectory_.frames.size() - 1) +
                                (trajectory_.success ? "  success" : "");
    std::vector<uint8_t> rgb = Unwrap(sim::EpisodeRgb(*cfg_, trajectory_, caption, size));
    py::array_t<uint8_t> out({size, size, 3});
    std::copy(rgb.begin(), rgb.end(), out.mutable_data());
    return std::move(out);
  }

 private:
  template <typename T>
  static py::array Copy(const std::vector<T>& v, const std::vector<py::ssize_t>& shape) {
    py::array_t<T> a(shape);
    std::copy(v.begin(), v.end(), a.mutable_data());
    return std::move(a);
  }

  std::shared_ptr<const sim::ScenarioConfig> cfg_;
  bool record_;
  std::unique_ptr<sim::Env> env_;
  std::vector<float> obs_, rewards_;
  sim::Trajectory trajectory_;
  sim::ApfController apf_;
  bool stepped_ = false;  // reset() since the env was made
  bool done_ = false;
};

}  // namespace

void BindEnv(py::module_& m) {
  py::class_<PyEnv>(m, "Env", R"doc(
One env of a scenario file with one fleet size (the core of ParallelEnv).

Env(scenario_file, seed=1, record=False): episode n is the n-th of seed's stream, as in
`flotilla eval --seed`. With record=True every frame is kept for render().)doc")
      .def(py::init<const std::string&, uint64_t, bool>(), py::arg("scenario_file"),
           py::arg("seed") = 1, py::arg("record") = false)
      .def_property_readonly("num_usvs", &PyEnv::k)
      .def_property_readonly("obs_dim", &PyEnv::obs_dim)
      .def_property_readonly("action_dim", [](const PyEnv&) { return sim::Env::kActionDim; })
      .def_property_readonly("scenario_name", [](const PyEnv& e) { return e.scenario().name; })
      .def_property_readonly("max_steps", [](const PyEnv& e) { return e.scenario().max_steps; })
      .def("seed", &PyEnv::Seed, py::arg("seed"), "Starts the episode stream of seed.")
      .def("reset", &PyEnv::Reset, "Starts the next episode; returns obs, float32 [K, obs_dim].")
      .def("step", &PyEnv::Step, py::arg("actions"),
           "actions float32 [K, 2] -> (obs [K, D], rewards [K], terminated, truncated, info).")
      .def("apf_actions", &PyEnv::ApfActions,
           "The APF baseline's actions for the current state, float32 [K, 2].")
      .def("render", &PyEnv::Render, py::arg("size") = 400,
           "The episode so far as uint8 [size, size, 3] (needs record=True).");
}

}  // namespace flotilla::python
