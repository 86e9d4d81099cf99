#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "python/src/arrays.h"
#include "python/src/bindings.h"
#include "python/src/scenario_file.h"
#include "sim/apf_controller.h"
#include "sim/vec_env.h"

namespace flotilla::python {
namespace {

// What the arrays of a PyVecEnv view: the envs' buffers and the per-step info, in one
// object that every view keeps alive (through a capsule, so no view refers to the VecEnv's
// Python object and nothing forms a cycle).
struct VecEnvState {
  std::shared_ptr<const sim::ScenarioConfig> cfg;
  std::unique_ptr<sim::VecEnv> env;
  std::vector<uint8_t> success, disconnected, episode_success;
  std::vector<int32_t> usv, obstacle, threat;
  std::vector<float> episode_return;
};

// E envs of one scenario (sim::VecEnv) with numpy arrays that view its buffers. Data path:
// actions [E, K, 2] float32 (checked, never copied) -> VecEnv::Step with the GIL released ->
// the per-step info written into buffers of its own -> the same read-only views every step:
// obs [E, K, D], rewards [E, K], terminated / truncated [E] and the info arrays. Finished
// envs reset in place; their last observation is info["final_obs"].
class PyVecEnv {
 public:
  PyVecEnv(const std::string& scenario_file, int num_envs, uint64_t seed, int threads)
      : state_(std::make_shared<VecEnvState>()) {
    if (num_envs < 1) {
      throw py::value_error("num_envs: " + std::to_string(num_envs) + ", must be >= 1");
    }
    if (threads < 1) {
      throw py::value_error("threads: " + std::to_string(threads) + ", must be >= 1");
    }
    VecEnvState& s = *state_;
    s.cfg = LoadScenarioFile(scenario_file);
    s.env = std::make_unique<sim::VecEnv>(*s.cfg, num_envs, seed, threads);
    const size_t e = static_cast<size_t>(num_envs);
    s.success.assign(e, 0);
    s.disconnected.assign(e, 0);
    s.episode_success.assign(e, 0);
    s.usv.assign(e, 0);
    s.obstacle.assign(e, 0);
    s.threat.assign(e, 0);
    s.episode_return.assign(e, 0);
    // The views are made once: the buffers never move.
    const py::capsule owner(new std::shared_ptr<VecEnvState>(state_),
                            [](void* p) { delete static_cast<std::shared_ptr<VecEnvState>*>(p); });
    const py::ssize_t n = num_envs, k = s.env->num_agents(), d = s.env->obs_dim();
    obs_ = View(s.env->obs(), {n, k, d}, owner);
    final_obs_ = View(s.env->final_obs(0), {n, k, d}, owner);
    rewards_ = View(s.env->rewards(), {n, k}, owner);
    terminated_ = FlagView(s.env->terminal(), n, owner);
    truncated_ = FlagView(s.env->truncated(), n, owner);
    info_ = {{"success", FlagView(s.success.data(), n, owner)},
             {"usv_collisions", View(s.usv.data(), {n}, owner)},
             {"obstacle_collisions", View(s.obstacle.data(), {n}, owner)},
             {"threat", View(s.threat.data(), {n}, owner)},
             {"disconnected", FlagView(s.disconnected.data(), n, owner)},
             {"episode_success", FlagView(s.episode_success.data(), n, owner)},
             {"episode_return", View(s.episode_return.data(), {n}, owner)},
             {"final_obs", final_obs_}};
  }

  const sim::VecEnv& env() const { return *state_->env; }
  int num_envs() const { return env().num_envs(); }
  int num_agents() const { return env().num_agents(); }
  int obs_dim() const { return env().obs_dim(); }
  const sim::ScenarioConfig& scenario() const { return *state_->cfg; }

  py::object Reset() {
    state_->env->Reset();
    was_reset_ = true;
    return obs_;
  }

  py::tuple Step(const py::array& actions) {
    if (!was_reset_) throw std::runtime_error("VecEnv.step() before reset(): call reset() first");
    const float* a =
        CheckedFloats(actions, {num_envs(), num_agents(), sim::Env::kActionDim}, "actions");
    {
      py::gil_scoped_release unlocked;
      state_->env->Step(a);
      WriteInfo();
    }
    py::dict info;
    for (const auto& [key, array] : info_) info[key] = array;
    return py::make_tuple(obs_, rewards_, terminated_, truncated_, info);
  }

  // The APF baseline's actions for every env's current state, [E, K, 2] (padding rows 0).
  py::array ApfActions() {
    if (!was_reset_) {
      throw std::runtime_error("VecEnv.apf_actions() before reset(): call reset() first");
    }
    const int e_count = num_envs(), rows = num_agents(), dim = sim::Env::kActionDim;
    py::array_t<float> out({e_count, rows, dim});
    float* a = out.mutable_data();
    std::fill(a, a + out.size(), 0.0f);
    for (int e = 0; e < e_count; ++e) {
      const size_t at = static_cast<size_t>(e) * rows;
      apf_.Act(env().env(e), env().obs() + at * obs_dim(), a + at * dim);
    }
    return std::move(out);
  }

 private:
  void WriteInfo() {
    VecEnvState& s = *state_;
    const sim::VecEnv& v = *s.env;
    for (int e = 0; e < v.num_envs(); ++e) {
      const sim::StepInfo& info = v.step_info(e);
      s.success[e] = info.success;
      s.disconnected[e] = !info.connected;
      s.usv[e] = info.usv_collisions;
      s.obstacle[e] = info.obstacle_collisions;
      s.threat[e] = info.threat_intrusions;
      s.episode_success[e] = 0;
      s.episode_return[e] = 0;
      if (v.done(e)) {
        const sim::EpisodeMetrics& m = v.finished(e);
        const int k = v.env(e).num_usvs();
        double sum = 0;
        for (int i = 0; i < k; ++i) sum += m.usv_return[i];
        s.episode_success[e] = m.success;
        s.episode_return[e] = static_cast<float>(sum / k);
      }
    }
  }

  // uint8 0/1 flags seen as numpy bool: one byte each, the same values.
  static py::object FlagView(const uint8_t* data, py::ssize_t n, const py::object& owner) {
    return View(reinterpret_cast<const bool*>(data), {n}, owner);
  }

  std::shared_ptr<VecEnvState> state_;
  py::object obs_, final_obs_, rewards_, terminated_, truncated_;
  std::vector<std::pair<const char*, py::object>> info_;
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
      .def("reset", &PyVecEnv::Reset, "Resets every env; returns obs, float32 [E, K, obs_dim].")
      .def("step", &PyVecEnv::Step, py::arg("actions"),
           R"doc(Steps every env with actions, float32 [E, K, 2] in [-1, 1] (clipped).

Returns (obs [E, K, D], rewards [E, K], terminated [E], truncated [E], info) with info a
dict of [E] arrays: success, usv_collisions, obstacle_collisions, threat, disconnected (this
step), episode_success and episode_return (per USV; for envs that finished this step) and
final_obs [E, K, D] (the last observation of envs that finished this step).)doc")
      .def("apf_actions", &PyVecEnv::ApfActions,
           "The APF baseline's actions for every env's current state, float32 [E, K, 2].");
}

}  // namespace flotilla::python
