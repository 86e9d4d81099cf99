#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <string>

#include "python/src/arrays.h"
#include "python/src/bindings.h"
#include "python/src/scenario_file.h"
#include "sim/apf_controller.h"
#include "sim/vec_env.h"

namespace flotilla::python {
namespace {

// E envs of one scenario (sim::VecEnv) with numpy arrays that view its buffers. Data path:
// actions [E, K, 2] float32 (checked, never copied) -> VecEnv::Step with the GIL released ->
// views of obs [E, K, D], rewards [E, K], terminated / truncated [E], and small per-step info
// arrays. Finished envs reset in place; their last observation is info["final_obs"].
class PyVecEnv {
 public:
  PyVecEnv(const std::string& scenario_file, int num_envs, uint64_t seed, int threads)
      : cfg_(LoadScenarioFile(scenario_file)) {
    if (num_envs < 1)
      throw py::value_error("num_envs: " + std::to_string(num_envs) + ", must be >= 1");
    if (threads < 1)
      throw py::value_error("threads: " + std::to_string(threads) + ", must be >= 1");
    env_ = std::make_unique<sim::VecEnv>(*cfg_, num_envs, seed, threads);
  }

  int num_envs() const { return env_->num_envs(); }
  int num_agents() const { return env_->num_agents(); }
  int obs_dim() const { return env_->obs_dim(); }
  const sim::ScenarioConfig& scenario() const { return *cfg_; }

  py::array Reset(const py::object& self) {
    env_->Reset();
    was_reset_ = true;
    return ObsView(env_->obs(), self);
  }

  py::tuple Step(const py::object& self, const py::array& actions) {
    if (!was_reset_) throw std::runtime_error("VecEnv.step() before reset(): call reset() first");
    const float* a =
        CheckedFloats(actions, {num_envs(), num_agents(), sim::Env::kActionDim}, "actions");
    {
      py::gil_scoped_release unlocked;
      env_->Step(a);
    }
    const int e_count = num_envs();
    py::array_t<bool> success(e_count), disconnected(e_count), episode_success(e_count);
    py::array_t<int32_t> usv(e_count), obstacle(e_count), threat(e_count);
    py::array_t<float> episode_return(e_count);
    auto s = success.mutable_unchecked<1>();
    auto d = disconnected.mutable_unchecked<1>();
    auto es = episode_success.mutable_unchecked<1>();
    auto u = usv.mutable_unchecked<1>();
    auto o = obstacle.mutable_unchecked<1>();
    auto t = threat.mutable_unchecked<1>();
    auto er = episode_return.mutable_unchecked<1>();
    for (int e = 0; e < e_count; ++e) {
      const sim::StepInfo& info = env_->step_info(e);
      s(e) = info.success;
      d(e) = !info.connected;
      u(e) = info.usv_collisions;
      o(e) = info.obstacle_collisions;
      t(e) = info.threat_intrusions;
      es(e) = false;
      er(e) = 0;
      if (env_->done(e)) {
        const sim::EpisodeMetrics& m = env_->finished(e);
        const int k = env_->env(e).num_usvs();
        es(e) = m.success;
        double sum = 0;
        for (int i = 0; i < k; ++i) sum += m.usv_return[i];
        er(e) = static_cast<float>(sum / k);
      }
    }
    py::dict info;
    info["success"] = success;
    info["usv_collisions"] = usv;
    info["obstacle_collisions"] = obstacle;
    info["threat"] = threat;
    info["disconnected"] = disconnected;
    info["episode_success"] = episode_success;
    info["episode_return"] = episode_return;
    info["final_obs"] = ObsView(env_->final_obs(0), self);
    const std::vector<py::ssize_t> per_env = {e_count};
    return py::make_tuple(ObsView(env_->obs(), self),
                          View(env_->rewards(), {e_count, num_agents()}, self),
                          FlagView(env_->terminal(), per_env, self),
                          FlagView(env_->truncated(), per_env, self), info);
  }

  // The APF baseline's actions for every env's current state, [E, K, 2] (padding rows 0).
  py::array ApfActions() {
    if (!was_reset_)
      throw std::runtime_error("VecEnv.apf_actions() before reset(): call reset() first");
    const int e_count = num_envs(), rows = num_agents(), dim = sim::Env::kActionDim;
    py::array_t<float> out({e_count, rows, dim});
    float* a = out.mutable_data();
    std::fill(a, a + out.size(), 0.0f);
    for (int e = 0; e < e_count; ++e) {
      const size_t at = static_cast<size_t>(e) * rows;
      apf_.Act(env_->env(e), env_->obs() + at * obs_dim(), a + at * dim);
    }
    return std::move(out);
  }

 private:
  py::array ObsView(const float* data, const py::object& self) const {
    return View(data, {num_envs(), num_agents(), obs_dim()}, self);
  }
  // uint8 0/1 flags seen as numpy bool (one byte each, the same values).
  static py::array FlagView(const uint8_t* data, const std::vector<py::ssize_t>& shape,
                            const py::object& self) {
    py::array a(py::dtype::of<bool>(), shape, {}, data, self);
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }

  std::shared_ptr<const sim::ScenarioConfig> cfg_;
  std::unique_ptr<sim::VecEnv> env_;
  sim::ApfController apf_;
  bool was_reset_ = false;
};

}  // namespace

void BindVecEnv(py::module_& m) {
  py::class_<PyVecEnv>(m, "VecEnv", R"doc(
E environments of one scenario file, stepped together in C++.

VecEnv(scenario_file, num_envs, seed, threads=1): env e is seeded (seed, e), so its episodes
do not depend on num_envs or threads. Arrays returned by reset() and step() are read-only
views of the env's buffers, overwritten by the next step: copy what you keep (np.copy).
Finished envs reset in place; their last observation is in info["final_obs"].)doc")
      .def(py::init<const std::string&, int, uint64_t, int>(), py::arg("scenario_file"),
           py::arg("num_envs"), py::arg("seed"), py::arg("threads") = 1)
      .def_property_readonly("num_envs", &PyVecEnv::num_envs)
      .def_property_readonly("num_agents", &PyVecEnv::num_agents,
                             "agent rows per env, K (a mixed fleet pads to its largest)")
      .def_property_readonly("obs_dim", &PyVecEnv::obs_dim)
      .def_property_readonly("action_dim", [](const PyVecEnv&) { return sim::Env::kActionDim; })
      .def_property_readonly("scenario_name", [](const PyVecEnv& v) { return v.scenario().name; })
      .def(
          "reset", [](py::object self) { return self.cast<PyVecEnv&>().Reset(self); },
          "Resets every env; returns obs, float32 [E, K, obs_dim].")
      .def(
          "step",
          [](py::object self, const py::array& actions) {
            return self.cast<PyVecEnv&>().Step(self, actions);
          },
          py::arg("actions"),
          R"doc(Steps every env with actions, float32 [E, K, 2] in [-1, 1] (clipped).

Returns (obs [E, K, D], rewards [E, K], terminated [E], truncated [E], info) with info a
dict of [E] arrays: success, usv_collisions, obstacle_collisions, threat, disconnected (this
step), episode_success and episode_return (per USV; for envs that finished this step) and
final_obs [E, K, D] (the last observation of envs that finished this step).)doc")
      .def("apf_actions", &PyVecEnv::ApfActions,
           "The APF baseline's actions for every env's current state, float32 [E, K, 2].");
}

}  // namespace flotilla::python
