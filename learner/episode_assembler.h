#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "common/env_spec.h"

namespace flotilla::learner {

// The fields of one TransitionBatch the assembler reads (rows as in messages.idl).
struct StreamedBatch {
  const float* obs = nullptr;
  const float* actions = nullptr;
  const float* rewards = nullptr;
  const uint8_t* terminal = nullptr;
  const uint8_t* truncated = nullptr;
  int count = 0;
  uint64_t policy_version = 0;
  uint32_t actor_id = 0;
  uint64_t sequence_number = 0;
  uint32_t num_envs = 0;  // transition t comes from env (first_env + t) % num_envs
  uint32_t first_env = 0;
};

// Steps of complete episodes, all acted by one policy version, with each agent's
// discounted return-to-go within its episode.
struct EpisodeBatch {
  uint64_t version = 0;
  int episodes = 0;
  int steps = 0;
  std::vector<float> obs;      // [steps][K][obs_dim]
  std::vector<float> actions;  // [steps][K][action_dim]
  std::vector<float> returns;  // [steps][K]
  double mean_return = 0;      // undiscounted, per agent and episode
};

// What the assembler did with the transitions it was given.
struct AssemblerCounts {
  uint64_t used = 0;     // in episodes handed to Take()
  uint64_t stale = 0;    // in episodes acted (partly) by a version older than the current
  uint64_t partial = 0;  // before the first episode start seen per env, or cut by a gap
};

// The on-policy learner's data path: rebuilds each actor env's episodes from the streamed
// batches (ingest thread: Insert), keeps the complete ones acted entirely by the current
// policy version and discards the rest, counting them (the staleness rule: version lag 0).
// Data path: Insert -> per (actor, env) open episode -> on its end, returns-to-go -> ready
// -> Take (training thread). SetVersion drops what the new version makes stale.
class EpisodeAssembler {
 public:
  EpisodeAssembler(const EnvSpec& spec, double gamma);

  void Insert(const StreamedBatch& batch);
  // From now on only episodes of `version` count; ready ones of other versions are dropped.
  void SetVersion(uint64_t version);
  // Waits up to `timeout` for at least `episodes` ready episodes and takes all that are ready.
  std::optional<EpisodeBatch> Take(int episodes, std::chrono::milliseconds timeout);
  AssemblerCounts counts() const;

 private:
  struct Episode {
    uint64_t version = 0;
    bool mixed = false;  // acted by more than one version
    int steps = 0;
    std::vector<float> obs, actions, rewards;
  };
  struct OpenEpisode {
    bool started = false;  // this env's episode start was seen
    Episode episode;
  };
  struct ActorStream {
    uint64_t next_sequence = 0;
    std::vector<OpenEpisode> envs;
  };
  void Finish(Episode&& e);  // with mu_ held
  void ResetStream(ActorStream* a, uint32_t num_envs);

  const EnvSpec spec_;
  const double gamma_;
  mutable std::mutex mu_;
  std::condition_variable ready_cv_;
  uint64_t version_ = 0;
  std::map<uint32_t, ActorStream> actors_;
  std::deque<Episode> ready_;
  AssemblerCounts counts_;
};

}  // namespace flotilla::learner
