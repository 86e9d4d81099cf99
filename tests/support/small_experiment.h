#pragma once

#include <fstream>
#include <string>

namespace flotilla::testing {

// Writes an experiment for process tests at `path`: paper_2usv, 16 envs paced at 2000 steps/s,
// small networks, a learner that trains after 1000 transitions on batches of 64 and
// evaluates 10 episodes; `learner_fields` are added inside learner { ... }. Returns `path`.
inline std::string WriteSmallExperiment(const std::string& path, const std::string& name,
                                        const std::string& learner_fields) {
  std::ofstream(path) << "name: \"" << name << "\"\n"
                      << "scenario_file: \"" << FLOTILLA_SOURCE_DIR
                      << "/deploy/configs/paper_2usv.textproto\"\n"
                      << "actor { envs: 16 max_env_steps_per_s: 2000 "
                      << "exploration { warmup_steps: 1000 } }\n"
                      << "policy { hidden: 32 hidden: 32 }\n"
                      << "learner { min_size_to_sample: 1000 trainer { batch_size: 64 } "
                      << "eval_episodes: 10 publish_every: 10 " << learner_fields << " }\n";
  return path;
}

}  // namespace flotilla::testing
