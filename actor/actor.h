#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "actor/rollout.h"
#include "common/dds/actor_status.h"
#include "common/dds/learner_status.h"
#include "common/dds/transition_sender.h"
#include "common/dds/weights_client.h"
#include "common/experiment.h"
#include "idl/messages.h"

namespace flotilla::actor {

// What one actor process is asked to do (flags, not experiment settings).
struct ActorOptions {
  std::string run;
  uint32_t actor_id = 0;
  int64_t max_steps = 0;  // env steps, 0 = until stopped
  std::string host;       // reported in ActorStatus
  // This life's id, stamped on every TransitionBatch (the main draws it at start; nonzero).
  uint64_t incarnation = 0;
  // The learner group's size (learner.replicas): the transitions go to, and the
  // acknowledgements and pacing come from, rank actor_id mod learner_replicas.
  int learner_replicas = 1;
};

// One flotilla-actor process: Rollout (envs + policy + exploration + batching) feeding a
// TransitionSender, a WeightsClient swapping in new policies between steps, and an
// ActorStatus about once per status period. It waits for the learner only when warm-up is
// over and no policy has arrived yet, and while the learner's status asks actors to slow
// down (the trainer is far behind the data); between, it steps at the pace that status sets
// (or the configured cap, whichever is slower). Written batches stay in the sender until the
// learner acknowledges them (LearnerStatus.acks), so a learner that is killed and resumed
// gets again what it had not journaled.
// Threads: the env loop (Run's caller) steps, enqueues batches and prints the status; a
// network thread writes the batches and the DDS status and follows the acknowledgements, so
// a send that blocks in the kernel toward a cut-off learner never stops the envs.
class Actor {
 public:
  using OnStatus = std::function<void(const flotilla_msg_ActorStatus&)>;

  static Result<std::unique_ptr<Actor>> Create(const dds::Domain& domain,
                                               const sim::ScenarioConfig& scenario,
                                               const ActorSettings& settings,
                                               const ActorOptions& options, OnStatus on_status);
  // Runs until `stop` is set or max_steps are done; then flushes (up to 2 s), publishes a
  // final status and returns.
  void Run(const std::atomic<bool>& stop);

 private:
  Actor() = default;
  // The rates of env steps and of time throttled, over the last 10 s and since the start.
  struct Rates {
    double steps_per_s = 0, steps_per_s_avg = 0, throttled = 0, throttled_avg = 0;
  };
  // Prints the status now and hands it to the network thread for DDS; the final one
  // (`stopping`, the thread joined) it publishes itself.
  void PublishStatus(bool stopping, const Rates& rates);
  // The network thread: holds the batches while the learner is silent, follows its
  // acknowledgements, writes what waits and the newest status, until `done`.
  void NetworkLoop();
  // Applies the learner's newest acknowledgement; a new learner incarnation, or the learner
  // heard again after a silence, gets the unacknowledged batches again.
  void FollowAcks();
  // Wakes the network thread: a batch or a status waits.
  void Wake();

  ActorOptions options_;
  ActorSettings settings_;
  std::unique_ptr<Rollout> rollout_;
  std::unique_ptr<dds::WeightsClient> weights_;
  std::unique_ptr<dds::TransitionSender> sender_;
  std::unique_ptr<dds::ActorStatusWriter> status_;
  std::unique_ptr<dds::LearnerStatusReader> learner_status_;
  bool throttled_ = false;
  double learner_pace_ = 0;  // env steps/s the learner's status asks for; 0: at will
  // Network thread only: no learner status for 3 s, so batches and status are held.
  bool learner_silent_ = false;
  OnStatus on_status_;
  std::mutex network_mu_;
  std::condition_variable network_cv_;
  bool network_done_ = false;                               // guarded by network_mu_
  bool network_work_ = false;                               // guarded by network_mu_
  std::optional<flotilla_msg_ActorStatus> pending_status_;  // guarded by network_mu_
  bool waiting_said_ = false;
  uint64_t learner_incarnation_ = 0;  // of the policy in use
  // Network thread only: the learner incarnation whose acknowledgements the sender follows.
  uint64_t acked_by_ = 0;
  // The learner was heard again after a silence: what it missed meanwhile (its lease may have
  // ended and DDS then drops the undelivered writes) is written again.
  bool rewind_pending_ = false;
};

}  // namespace flotilla::actor
