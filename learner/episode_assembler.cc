#include "learner/episode_assembler.h"

#include <utility>

namespace flotilla::learner {
namespace {

// An env whose episodes never end would grow without bound: past this it counts as cut.
constexpr int kMaxEpisodeSteps = 1 << 16;

}  // namespace

EpisodeAssembler::EpisodeAssembler(const EnvSpec& spec, double gamma)
    : spec_(spec), gamma_(gamma) {}

void EpisodeAssembler::ResetStream(ActorStream* a, uint32_t num_envs) {
  for (const OpenEpisode& o : a->envs) counts_.partial += static_cast<uint64_t>(o.episode.steps);
  a->envs.assign(num_envs, OpenEpisode());
}

void EpisodeAssembler::Insert(const StreamedBatch& b) {
  const size_t k = static_cast<size_t>(spec_.num_agents);
  const size_t obs_row = k * spec_.obs_dim, act_row = k * spec_.action_dim;
  std::lock_guard<std::mutex> lock(mu_);
  if (b.num_envs == 0) {
    counts_.partial += static_cast<uint64_t>(b.count);  // an actor that does not say its envs
    return;
  }
  ActorStream& a = actors_[b.actor_id];
  // A new actor, a restarted one (sequence from 0) or lost batches: episodes open so far
  // cannot be completed.
  if (a.envs.size() != b.num_envs || b.sequence_number != a.next_sequence) {
    ResetStream(&a, b.num_envs);
  }
  a.next_sequence = b.sequence_number + 1;
  for (int t = 0; t < b.count; ++t) {
    OpenEpisode& o = a.envs[(b.first_env + static_cast<uint32_t>(t)) % b.num_envs];
    const size_t row = static_cast<size_t>(t);
    const bool done = b.terminal[row * k] != 0 || b.truncated[row * k] != 0;
    if (!o.started) {
      ++counts_.partial;
      o.started = done;  // the next transition of this env begins an episode
      continue;
    }
    Episode& e = o.episode;
    if (e.steps == 0) {
      e.version = b.policy_version;
    } else if (e.version != b.policy_version) {
      e.mixed = true;
    }
    e.obs.insert(e.obs.end(), b.obs + row * obs_row, b.obs + (row + 1) * obs_row);
    e.actions.insert(e.actions.end(), b.actions + row * act_row, b.actions + (row + 1) * act_row);
    e.rewards.insert(e.rewards.end(), b.rewards + row * k, b.rewards + (row + 1) * k);
    ++e.steps;
    if (done) {
      Finish(std::exchange(e, Episode()));
    } else if (e.steps >= kMaxEpisodeSteps) {
      counts_.partial += static_cast<uint64_t>(e.steps);
      o = OpenEpisode();
    }
  }
}

void EpisodeAssembler::Finish(Episode&& e) {
  if (e.mixed || e.version != version_) {
    counts_.stale += static_cast<uint64_t>(e.steps);
    return;
  }
  ready_.push_back(std::move(e));
  ready_cv_.notify_one();
}

void EpisodeAssembler::SetVersion(uint64_t version) {
  std::lock_guard<std::mutex> lock(mu_);
  version_ = version;
  while (!ready_.empty() && ready_.front().version != version) {
    counts_.stale += static_cast<uint64_t>(ready_.front().steps);
    ready_.pop_front();
  }
}

std::optional<EpisodeBatch> EpisodeAssembler::Take(int episodes,
                                                   std::chrono::milliseconds timeout) {
  std::deque<Episode> taken;
  EpisodeBatch out;
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (!ready_cv_.wait_for(lock, timeout,
                            [&] { return static_cast<int>(ready_.size()) >= episodes; })) {
      return std::nullopt;
    }
    taken.swap(ready_);
    out.version = version_;
    for (const Episode& e : taken) out.steps += e.steps;
    counts_.used += static_cast<uint64_t>(out.steps);
  }
  // Concatenated outside the lock: the ingest thread keeps inserting meanwhile.
  const size_t k = static_cast<size_t>(spec_.num_agents);
  out.obs.reserve(static_cast<size_t>(out.steps) * k * spec_.obs_dim);
  out.actions.reserve(static_cast<size_t>(out.steps) * k * spec_.action_dim);
  out.returns.resize(static_cast<size_t>(out.steps) * k);
  size_t first = 0;
  double total = 0;
  for (const Episode& e : taken) {
    out.obs.insert(out.obs.end(), e.obs.begin(), e.obs.end());
    out.actions.insert(out.actions.end(), e.actions.begin(), e.actions.end());
    for (size_t i = 0; i < k; ++i) {
      double g = 0;
      for (int t = e.steps - 1; t >= 0; --t) {
        const float r = e.rewards[static_cast<size_t>(t) * k + i];
        g = r + gamma_ * g;
        out.returns[(first + static_cast<size_t>(t)) * k + i] = static_cast<float>(g);
        total += r;
      }
    }
    first += static_cast<size_t>(e.steps);
    ++out.episodes;
  }
  out.mean_return = total / (static_cast<double>(k) * out.episodes);
  return out;
}

AssemblerCounts EpisodeAssembler::counts() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counts_;
}

}  // namespace flotilla::learner
