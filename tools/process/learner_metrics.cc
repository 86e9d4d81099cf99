#include "tools/process/learner_metrics.h"

namespace flotilla::tools {

void ExportLearnerProgress(const learner::ProgressRecord& r, const std::string& run,
                           MetricsExporter* m) {
  const std::map<std::string, std::string> l = {{"run", run}};
  m->Total("flotilla_learner_updates_total", "training updates (resumed runs included)", l,
           double(r.updates));
  m->Total("flotilla_transitions_received_total", "transitions the learner accepted", l,
           double(r.transitions));
  m->Total("flotilla_learner_rejected_total", "transition batches rejected by validation", l,
           double(r.rejected));
  m->Total("flotilla_learner_gaps_total", "transition batches missing in actors' sequences", l,
           double(r.gaps));
  m->Total("flotilla_learner_discarded_total", "on-policy transitions not used (stale/partial)", l,
           double(r.discarded));
  m->Level("flotilla_policy_lag_updates", "mean policy lag of the last sampled batch (updates)", l,
           r.lag_mean);
  m->Level("flotilla_policy_lag_max_updates", "largest policy lag in the last sampled batch", l,
           double(r.lag_max));
  m->Level("flotilla_learner_policy_version", "newest policy version published", l,
           double(r.policy_version));
  m->Level("flotilla_learner_replay_size", "transitions in the replay table", l,
           double(r.replay_size));
  m->Level("flotilla_learner_updates_per_second", "updates per second over the last 10 s", l,
           r.updates_per_s);
  m->Level("flotilla_learner_updates_per_second_average", "updates per second since the start", l,
           r.updates_per_s_avg);
  m->Level("flotilla_learner_transitions_per_second",
           "transitions in per second over the last 10 s", l, r.transitions_per_s);
  m->Level("flotilla_learner_transitions_per_second_average",
           "transitions in per second since the start", l, r.transitions_per_s_avg);
  m->Level("flotilla_learner_actors_alive", "actors whose transitions arrive", l,
           double(r.actors_alive));
  const dds::LatencyHistogram& h = r.ingest_latency;
  m->Distribution("flotilla_ingest_batch_latency_seconds",
                  "time from an actor's write of a transition batch to the learner's accept "
                  "(the two hosts' wall clocks)",
                  l, std::vector<double>(h.kBounds.begin(), h.kBounds.end()),
                  std::vector<uint64_t>(h.counts.begin(), h.counts.end()), h.sum_s);
  if (r.eval_success_rate) {
    m->Level("flotilla_learner_eval_success_rate", "success rate of the newest evaluation", l,
             *r.eval_success_rate);
  }
}

}  // namespace flotilla::tools
